//! The bounded fuzz run of continuous integration: the corpus and a few tens of thousands of generated
//! cases, with a fixed seed; every case must end in a clean one-line error or a finite result. The
//! number of cases can be raised with `VDC_FUZZ_CASES` (a release runs a million, see the README).

#[test]
fn generated_inputs_end_cleanly() {
    let cases = std::env::var("VDC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30_000);
    let report = vdc_fuzz::run(11, cases, |_| {});
    assert!(report.corpus >= 10, "corpus replayed: {}", report.corpus);
    // The generators reach both outcomes on every target.
    for k in 0..3 {
        assert!(report.errors[k] > 0, "{report:?}");
        assert!(report.errors[k] < report.cases[k], "{report:?}");
    }
    assert!(
        report.findings.is_empty(),
        "{} findings, first: {:?}",
        report.findings.len(),
        &report.findings[..report.findings.len().min(5)]
    );
}
