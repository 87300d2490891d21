//! Reading JSON Lines input with bounded memory, and JSON objects that keep every key.
//!
//! [`LineReader`] hands out one line at a time and never holds more than [`MAX_LINE_BYTES`] of a line: a
//! stream without a newline (`/dev/zero`, a stuck producer) ends with an error naming the line instead of
//! growing without bound. [`parse_line`] reads one line as JSON whose objects keep their entries in the order
//! written, duplicates included, so that a repeated key is reported rather than silently overwritten (the
//! ordinary JSON map keeps only the last value).

use std::fmt;
use std::io::BufRead;

use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

use crate::error::{CliError, LineError};

/// Longest input line accepted, in bytes (256 MiB). Generous: one state of a 20 000-joint robot with every
/// link pose, as `vdc dynamics` writes it, is about 6 MB, and the tests read a line of 45 MB.
pub const MAX_LINE_BYTES: usize = 256 << 20;

/// Lines of a JSON Lines input, read with bounded memory.
pub struct LineReader<R> {
    reader: R,
    input: String,
    buffer: Vec<u8>,
    line_number: usize,
    limit: usize,
}

impl<R: BufRead> LineReader<R> {
    /// Reads `reader`; `input` names it in errors (a path, or `<stdin>`).
    pub fn new(reader: R, input: impl Into<String>) -> Self {
        Self::with_limit(reader, input, MAX_LINE_BYTES)
    }

    /// The same with another longest line (for tests).
    pub fn with_limit(reader: R, input: impl Into<String>, limit: usize) -> Self {
        LineReader {
            reader,
            input: input.into(),
            buffer: Vec::new(),
            line_number: 0,
            limit,
        }
    }

    /// The input's name, as errors give it.
    pub fn input(&self) -> &str {
        &self.input
    }

    /// The number of the line last returned (from 1).
    pub fn line_number(&self) -> usize {
        self.line_number
    }

    /// An error about the line last returned.
    pub fn line_error(&self, error: LineError) -> CliError {
        CliError::InputLine {
            input: self.input.clone(),
            line: self.line_number,
            error: Box::new(error),
        }
    }

    /// The next line as text, without its line ending; `None` at the end of the input. A line longer than
    /// the limit or not valid UTF-8 is an error naming it; so is a read error.
    pub fn next_line(&mut self) -> Result<Option<&str>, CliError> {
        self.buffer.clear();
        let mut ended = false;
        loop {
            let available = match self.reader.fill_buf() {
                Ok(bytes) => bytes,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(source) => {
                    return Err(CliError::Read {
                        path: self.input.clone(),
                        source,
                    });
                }
            };
            if available.is_empty() {
                break;
            }
            let (take, found_end) = match available.iter().position(|&b| b == b'\n') {
                Some(at) => (at + 1, true),
                None => (available.len(), false),
            };
            if self.buffer.len() + take > self.limit + 1 {
                self.line_number += 1;
                return Err(self.line_error(LineError::TooLong { limit: self.limit }));
            }
            self.buffer.extend_from_slice(&available[..take]);
            self.reader.consume(take);
            if found_end {
                ended = true;
                break;
            }
        }
        if self.buffer.is_empty() && !ended {
            return Ok(None);
        }
        self.line_number += 1;
        if self.buffer.last() == Some(&b'\n') {
            self.buffer.pop();
            if self.buffer.last() == Some(&b'\r') {
                self.buffer.pop();
            }
        }
        if self.buffer.len() > self.limit {
            return Err(self.line_error(LineError::TooLong { limit: self.limit }));
        }
        match std::str::from_utf8(&self.buffer) {
            Ok(text) => Ok(Some(text)),
            Err(_) => Err(CliError::InputLine {
                input: self.input.clone(),
                line: self.line_number,
                error: Box::new(LineError::NotText),
            }),
        }
    }
}

/// A JSON value whose objects keep every entry in the order written, repeated keys included.
#[derive(Debug, Clone, PartialEq)]
pub enum Json {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number, as a double (integers beyond 2⁵³ round).
    Number(f64),
    /// A string.
    String(String),
    /// An array.
    Array(Vec<Json>),
    /// An object: its entries in order, duplicates kept.
    Object(Vec<(String, Json)>),
}

impl Json {
    /// The JSON type name, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Json::Null => "null",
            Json::Bool(_) => "a boolean",
            Json::Number(_) => "a number",
            Json::String(_) => "a string",
            Json::Array(_) => "an array",
            Json::Object(_) => "an object",
        }
    }

    /// At most 40 characters of the value written as JSON, for messages.
    pub fn abbreviated(&self) -> String {
        const MAX: usize = 40;
        let mut text = String::new();
        self.write_abbreviated(&mut text, MAX + 1);
        match text.char_indices().nth(MAX) {
            Some((at, _)) => format!("{}...", &text[..at]),
            None => text,
        }
    }

    /// Writes the value as JSON until `text` holds `budget` characters (enough for a message).
    fn write_abbreviated(&self, text: &mut String, budget: usize) {
        if text.len() >= budget {
            return;
        }
        match self {
            Json::Null => text.push_str("null"),
            Json::Bool(b) => text.push_str(if *b { "true" } else { "false" }),
            Json::Number(x) => text.push_str(&x.to_string()),
            Json::String(s) => text
                .push_str(&serde_json::Value::String(s.chars().take(budget).collect()).to_string()),
            Json::Array(items) => {
                text.push('[');
                for (k, item) in items.iter().enumerate() {
                    if text.len() >= budget {
                        return;
                    }
                    if k > 0 {
                        text.push(',');
                    }
                    item.write_abbreviated(text, budget);
                }
                text.push(']');
            }
            Json::Object(entries) => {
                text.push('{');
                for (k, (key, value)) in entries.iter().enumerate() {
                    if text.len() >= budget {
                        return;
                    }
                    if k > 0 {
                        text.push(',');
                    }
                    text.push_str(&serde_json::Value::String(key.clone()).to_string());
                    text.push(':');
                    value.write_abbreviated(text, budget);
                }
                text.push('}');
            }
        }
    }
}

impl<'de> Deserialize<'de> for Json {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Json, D::Error> {
        deserializer.deserialize_any(JsonVisitor)
    }
}

struct JsonVisitor;

impl<'de> Visitor<'de> for JsonVisitor {
    type Value = Json;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_unit<E>(self) -> Result<Json, E> {
        Ok(Json::Null)
    }

    fn visit_bool<E>(self, v: bool) -> Result<Json, E> {
        Ok(Json::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Json, E> {
        Ok(Json::Number(v as f64))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Json, E> {
        Ok(Json::Number(v as f64))
    }

    fn visit_f64<E>(self, v: f64) -> Result<Json, E> {
        Ok(Json::Number(v))
    }

    fn visit_str<E>(self, v: &str) -> Result<Json, E> {
        Ok(Json::String(v.to_string()))
    }

    fn visit_string<E>(self, v: String) -> Result<Json, E> {
        Ok(Json::String(v))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Json, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element()? {
            items.push(item);
        }
        Ok(Json::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Json, A::Error> {
        let mut entries = Vec::new();
        while let Some(entry) = map.next_entry::<String, Json>()? {
            entries.push(entry);
        }
        Ok(Json::Object(entries))
    }
}

/// Parses one line as JSON; errors say where the parser stopped.
pub fn parse_line(text: &str) -> Result<Json, LineError> {
    serde_json::from_str(text).map_err(|e| LineError::NotJson {
        where_: match e.column() {
            0 => "at the end of the line".to_string(),
            c => format!("column {c}"),
        },
        message: parser_message(&e),
    })
}

/// The parser's message without its position (the line is ours; the column is reported apart).
fn parser_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(at) => text[..at].to_string(),
        None => text,
    }
}

/// A size for messages: `256 MiB` when a whole number of mebibytes, else in bytes.
pub fn size_text(bytes: usize) -> String {
    const MIB: usize = 1 << 20;
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// The first key that appears twice among `entries`, if any.
pub fn repeated_key(entries: &[(String, Json)]) -> Option<&str> {
    let mut seen = std::collections::HashSet::with_capacity(entries.len());
    entries
        .iter()
        .map(|(key, _)| key.as_str())
        .find(|key| !seen.insert(*key))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(text: &[u8], limit: usize) -> Vec<Result<String, String>> {
        let mut reader = LineReader::with_limit(text, "<test>", limit);
        let mut out = Vec::new();
        loop {
            match reader.next_line() {
                Ok(Some(line)) => out.push(Ok(line.to_string())),
                Ok(None) => return out,
                Err(e) => {
                    out.push(Err(e.to_string()));
                    return out;
                }
            }
        }
    }

    #[test]
    fn sizes_print_in_mebibytes_when_whole() {
        assert_eq!(size_text(MAX_LINE_BYTES), "256 MiB");
        assert_eq!(size_text(5), "5 bytes");
        assert_eq!(size_text((1 << 20) + 1), "1048577 bytes");
    }

    #[test]
    fn lines_end_with_or_without_a_newline() {
        assert_eq!(
            lines(b"a\r\nbc\n\nd", 10),
            [
                Ok("a".into()),
                Ok("bc".into()),
                Ok("".into()),
                Ok("d".into())
            ]
        );
        assert!(lines(b"", 10).is_empty());
    }

    #[test]
    fn a_line_at_the_limit_passes_one_beyond_is_an_error() {
        assert_eq!(lines(b"12345\n", 5), [Ok("12345".into())]);
        assert_eq!(lines(b"12345", 5), [Ok("12345".into())]);
        let result = lines(b"ok\n123456\n", 5);
        assert_eq!(result[0], Ok("ok".into()));
        assert_eq!(
            result[1],
            Err("<test>: line 2: longer than 5 bytes (the limit of one input line)".into())
        );
    }

    #[test]
    fn an_endless_line_stops_at_the_limit() {
        // An endless stream of zero bytes without a newline, like /dev/zero.
        let endless = std::io::BufReader::with_capacity(4096, std::io::repeat(0));
        let mut reader = LineReader::with_limit(endless, "<zeros>", 1 << 20);
        let e = reader.next_line().unwrap_err().to_string();
        assert_eq!(
            e,
            "<zeros>: line 1: longer than 1 MiB (the limit of one input line)"
        );
    }

    #[test]
    fn objects_keep_repeated_keys() {
        let value = parse_line(r#"{"q": {"a": 1, "a": 2}, "q": 3}"#).unwrap();
        let Json::Object(entries) = value else {
            panic!("an object")
        };
        assert_eq!(repeated_key(&entries), Some("q"));
        let Json::Object(inner) = &entries[0].1 else {
            panic!("an object")
        };
        assert_eq!(repeated_key(inner), Some("a"));
        assert_eq!(inner[1], ("a".to_string(), Json::Number(2.0)));
    }

    #[test]
    fn abbreviations_stay_short_for_huge_values() {
        let long = Json::Array(vec![Json::Number(1.5); 1_000_000]);
        assert_eq!(
            long.abbreviated(),
            "[1.5,1.5,1.5,1.5,1.5,1.5,1.5,1.5,1.5,1.5..."
        );
        assert_eq!(Json::String("x".into()).abbreviated(), "\"x\"");
    }
}
