//! The virtual decomposition: a directed graph of subsystems joined by cutting points.
//!
//! Nodes are subsystems — an *object* per rigid body, a *joint* per movable joint. Edges are cutting
//! points, directed from the driving subsystem to the driven one, each with its frame. As in the paper,
//! joint `j` has the cut `T_j` on its parent body (driving cut of that body, driven cut of the joint) and
//! `B_j` on its child body (driving cut of the joint, driven cut of the body). Node and edge order is the
//! model's depth-first order, fixed here rather than left to the graph library, and every export lists
//! things in that order.

use std::fmt::Write as _;

use petgraph::graph::{DiGraph, NodeIndex};
use serde_json::{Value, json};

use crate::model::Model;
use crate::spatial::Transform;

/// A subsystem of the decomposition.
#[derive(Debug, Clone, PartialEq)]
pub enum Subsystem {
    /// A rigid body (object), by body index.
    Object {
        /// Index into [`Model::bodies`].
        body: usize,
        /// The body frame's link name.
        name: String,
    },
    /// A movable joint, by joint index.
    Joint {
        /// Index into [`Model::joints`].
        joint: usize,
        /// The joint's name.
        name: String,
    },
}

impl std::fmt::Display for Subsystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Subsystem::Object { name, .. } => write!(f, "object {name}"),
            Subsystem::Joint { name, .. } => write!(f, "joint {name}"),
        }
    }
}

/// Which of a joint's two cuts an edge is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CutSide {
    /// `T_j`: on the parent body, driven cut of the joint.
    Top,
    /// `B_j`: on the child body, driving cut of the joint.
    Bottom,
}

/// A cutting point: the edge from its driving subsystem to its driven one.
#[derive(Debug, Clone, PartialEq)]
pub struct Cut {
    /// `T_<joint>` or `B_<joint>`.
    pub name: String,
    /// The joint the cut belongs to.
    pub joint: usize,
    /// Which side of the joint.
    pub side: CutSide,
    /// The body the cut's frame is fixed to.
    pub body: usize,
    /// Placement of the cut frame in that body's frame.
    pub placement: Transform,
}

impl std::fmt::Display for Cut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

/// A maximal serial chain of movable joints from a branching body (or the base) to a leaf body.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// Joint indices from root to tip.
    pub joints: Vec<usize>,
    /// The body the arm starts from.
    pub root_body: usize,
    /// The leaf body at the tip.
    pub tip_body: usize,
    /// Index into [`Model::frames`] of the arm's end-effector frame: the last link welded to the tip body,
    /// or the tip body's own frame.
    pub tip_frame: usize,
}

/// One U-matrix the decomposition uses, between two named frames.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTransform {
    /// The frame {A} of `^A U_B`.
    pub from: String,
    /// The frame {B} of `^A U_B`.
    pub to: String,
    /// True when the placement depends on a joint coordinate (across a joint).
    pub across_joint: bool,
    /// `^A T_B`; its [`Transform::u_matrix`] is `^A U_B`.
    pub transform: Transform,
}

/// The decomposition graph of a model, with its arms.
///
/// ```
/// use vdc_graph::{CutSide, Decomposition, Inertial, JointSpec, RobotBuilder, Subsystem};
///
/// // A torso on a waist joint, carrying two one-joint arms.
/// let model = RobotBuilder::new("torso")
///     .link("base")
///     .body("torso", Inertial::solid_box(5.0, [0.0; 3], [0.3, 0.3, 0.5]))
///     .body("left", Inertial::solid_cylinder(1.0, [0.0, 0.0, 0.15], 0.03, 0.3))
///     .body("right", Inertial::solid_cylinder(1.0, [0.0, 0.0, 0.15], 0.03, 0.3))
///     .revolute("waist", "base", "torso", JointSpec::new())
///     .revolute("left_shoulder", "torso", "left", JointSpec::new().xyz([0.0, 0.2, 0.4]).axis([0.0, 1.0, 0.0]))
///     .revolute("right_shoulder", "torso", "right", JointSpec::new().xyz([0.0, -0.2, 0.4]).axis([0.0, 1.0, 0.0]))
///     .build()?;
/// let decomposition = Decomposition::new(&model);
/// // Four objects and three joints; two cuts per joint, driving -> driven.
/// assert_eq!(decomposition.subsystems().count(), 7);
/// let (driving, cut, driven) = decomposition.cuts().nth(2).unwrap();
/// assert_eq!(cut.name, "T_left_shoulder");
/// assert_eq!(cut.side, CutSide::Top);
/// assert_eq!(driving.to_string(), "object torso");
/// assert!(matches!(driven, Subsystem::Joint { name, .. } if name == "left_shoulder"));
/// // The torso branches: each shoulder starts an arm; the waist belongs to none.
/// assert_eq!(decomposition.arms().len(), 2);
/// // Every U-matrix at a configuration, e.g. across the left shoulder at 0.3 rad.
/// let u = decomposition.u_matrices(&model, &[0.0, 0.3, 0.0]);
/// let across = u.iter().find(|m| m.from == "T_left_shoulder").unwrap();
/// assert!(across.across_joint && across.to == "B_left_shoulder");
/// # Ok::<(), vdc_graph::GraphError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Decomposition {
    graph: DiGraph<Subsystem, Cut>,
    object_nodes: Vec<NodeIndex>,
    joint_nodes: Vec<NodeIndex>,
    arms: Vec<Arm>,
}

/// Name of a body's own frame: `B_<joint>` for a driven body, the link name for the root.
pub fn body_frame_name(model: &Model, body: usize) -> String {
    match model.joint_of_body(body) {
        Some(j) => format!("B_{}", j.name),
        None => model.bodies()[0].name.clone(),
    }
}

impl Decomposition {
    /// Builds the graph and finds the arms.
    pub fn new(model: &Model) -> Decomposition {
        let mut graph = DiGraph::with_capacity(model.bodies().len() + model.dof(), 2 * model.dof());
        let mut object_nodes = vec![NodeIndex::end(); model.bodies().len()];
        let mut joint_nodes = Vec::with_capacity(model.dof());
        object_nodes[0] = graph.add_node(Subsystem::Object {
            body: 0,
            name: model.bodies()[0].name.clone(),
        });
        for (j, joint) in model.joints().iter().enumerate() {
            let jn = graph.add_node(Subsystem::Joint {
                joint: j,
                name: joint.name.clone(),
            });
            let b = joint.child_body;
            let on = graph.add_node(Subsystem::Object {
                body: b,
                name: model.bodies()[b].name.clone(),
            });
            joint_nodes.push(jn);
            object_nodes[b] = on;
            graph.add_edge(
                object_nodes[joint.parent_body],
                jn,
                Cut {
                    name: format!("T_{}", joint.name),
                    joint: j,
                    side: CutSide::Top,
                    body: joint.parent_body,
                    placement: joint.placement,
                },
            );
            graph.add_edge(
                jn,
                on,
                Cut {
                    name: format!("B_{}", joint.name),
                    joint: j,
                    side: CutSide::Bottom,
                    body: b,
                    placement: Transform::identity(),
                },
            );
        }
        let arms = find_arms(model);
        Decomposition {
            graph,
            object_nodes,
            joint_nodes,
            arms,
        }
    }

    /// The graph itself (nodes: subsystems; edges: cuts, driving → driven).
    pub fn graph(&self) -> &DiGraph<Subsystem, Cut> {
        &self.graph
    }

    /// Graph node of each body, by body index.
    pub fn object_nodes(&self) -> &[NodeIndex] {
        &self.object_nodes
    }

    /// Graph node of each joint, by joint index.
    pub fn joint_nodes(&self) -> &[NodeIndex] {
        &self.joint_nodes
    }

    /// The arms, in depth-first order of their first joint.
    pub fn arms(&self) -> &[Arm] {
        &self.arms
    }

    /// The subsystems in model order: the root object, then for each joint j the joint and the object it
    /// drives.
    pub fn subsystems(&self) -> impl Iterator<Item = &Subsystem> {
        self.graph.node_weights()
    }

    /// Cuts in model order: `T_j`, `B_j` for each joint j, each as (driving subsystem, cut, driven
    /// subsystem).
    pub fn cuts(&self) -> impl Iterator<Item = (&Subsystem, &Cut, &Subsystem)> {
        self.graph.edge_indices().filter_map(|e| {
            let (a, b) = self.graph.edge_endpoints(e)?;
            Some((&self.graph[a], &self.graph[e], &self.graph[b]))
        })
    }

    /// Every U-matrix of the decomposition at configuration `q` (model order): for each body, from its
    /// frame to every other frame on it (the `T` cuts of its child joints and the links welded to it),
    /// then across each joint from `T_j` to `B_j`. Joints beyond the length of `q` are taken at 0.
    pub fn u_matrices(&self, model: &Model, q: &[f64]) -> Vec<NamedTransform> {
        let mut out = Vec::new();
        for (b, body) in model.bodies().iter().enumerate() {
            let from = body_frame_name(model, b);
            for &f in body.links.iter().skip(1) {
                let frame = &model.frames()[f];
                out.push(NamedTransform {
                    from: from.clone(),
                    to: frame.name.clone(),
                    across_joint: false,
                    transform: frame.placement,
                });
            }
            for &c in &body.children {
                let joint = model.joint_of_body(c).expect("children are driven bodies");
                out.push(NamedTransform {
                    from: from.clone(),
                    to: format!("T_{}", joint.name),
                    across_joint: false,
                    transform: joint.placement,
                });
            }
        }
        for (j, joint) in model.joints().iter().enumerate() {
            out.push(NamedTransform {
                from: format!("T_{}", joint.name),
                to: format!("B_{}", joint.name),
                across_joint: true,
                transform: joint.motion(q.get(j).copied().unwrap_or(0.0)),
            });
        }
        out
    }

    /// A readable listing: subsystems, joints in internal order, cuts and arms.
    pub fn to_text(&self, model: &Model) -> String {
        let mut s = String::new();
        let count =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let _ = writeln!(
            s,
            "robot {}: {}, {}, {}, {}",
            model.name(),
            count(model.bodies().len(), "object", "objects"),
            count(model.dof(), "joint", "joints"),
            count(self.graph.edge_count(), "cut", "cuts"),
            count(self.arms.len(), "arm", "arms")
        );
        s.push_str("objects (rigid bodies after merging fixed joints):\n");
        for (b, body) in model.bodies().iter().enumerate() {
            let links: Vec<&str> = body
                .links
                .iter()
                .map(|&f| model.frames()[f].name.as_str())
                .collect();
            let role = if b == 0 {
                " (root, fixed to the world)"
            } else {
                ""
            };
            let c = body.inertial.com;
            let _ = writeln!(
                s,
                "  {b:>3} {}{role}: frame {}, mass {} kg, mass centre [{}, {}, {}] m, links [{}]",
                body.name,
                body_frame_name(model, b),
                fmt_num(body.inertial.mass),
                fmt_num(c.x),
                fmt_num(c.y),
                fmt_num(c.z),
                links.join(", ")
            );
        }
        s.push_str("joints (internal order):\n");
        for (j, joint) in model.joints().iter().enumerate() {
            let a = joint.axis;
            let _ = writeln!(
                s,
                "  {j:>3} {} {} axis [{}, {}, {}]: {} -> {}",
                joint.name,
                joint.kind.as_str(),
                fmt_num(a.x),
                fmt_num(a.y),
                fmt_num(a.z),
                model.bodies()[joint.parent_body].name,
                model.bodies()[joint.child_body].name
            );
        }
        s.push_str("cuts (driving -> driven):\n");
        for (from, cut, to) in self.cuts() {
            let _ = writeln!(s, "  {}: {from} -> {to}", cut.name);
        }
        s.push_str("arms (root -> tip):\n");
        for (i, arm) in self.arms.iter().enumerate() {
            let names: Vec<&str> = arm
                .joints
                .iter()
                .map(|&j| model.joints()[j].name.as_str())
                .collect();
            let _ = writeln!(
                s,
                "  {i:>3} from {}: {} (tip frame {})",
                model.bodies()[arm.root_body].name,
                names.join(", "),
                model.frames()[arm.tip_frame].name
            );
        }
        s
    }

    /// The JSON export: `robot`, `joints` (internal order), `objects`, `cuts`, `arms` and `u_matrices` at `q`
    /// (joints beyond its length at 0).
    pub fn to_json(&self, model: &Model, q: &[f64]) -> Value {
        let joints: Vec<Value> = model
            .joints()
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                json!({
                    "index": j,
                    "name": joint.name,
                    "type": joint.kind.as_str(),
                    "axis": [joint.axis.x, joint.axis.y, joint.axis.z],
                    "parent_body": model.bodies()[joint.parent_body].name,
                    "child_body": model.bodies()[joint.child_body].name,
                    "q": q.get(j).copied().unwrap_or(0.0),
                })
            })
            .collect();
        let objects: Vec<Value> = model
            .bodies()
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let c = body.inertial.com;
                json!({
                    "index": b,
                    "name": body.name,
                    "frame": body_frame_name(model, b),
                    "parent": body.parent.map(|p| model.bodies()[p].name.clone()),
                    "mass": body.inertial.mass,
                    "com": [c.x, c.y, c.z],
                    "links": body.links.iter().map(|&f| model.frames()[f].name.clone()).collect::<Vec<_>>(),
                })
            })
            .collect();
        let cuts: Vec<Value> = self
            .cuts()
            .map(|(from, cut, to)| {
                json!({
                    "name": cut.name,
                    "driving": from.to_string(),
                    "driven": to.to_string(),
                    "body": model.bodies()[cut.body].name,
                })
            })
            .collect();
        let arms: Vec<Value> = self
            .arms
            .iter()
            .map(|arm| {
                Value::Array(
                    arm.joints
                        .iter()
                        .map(|&j| Value::String(model.joints()[j].name.clone()))
                        .collect(),
                )
            })
            .collect();
        let u: Vec<Value> = self
            .u_matrices(model, q)
            .into_iter()
            .map(|nt| {
                let m = nt.transform.u_matrix();
                let rows: Vec<Vec<f64>> = (0..6)
                    .map(|r| (0..6).map(|c| m[(r, c)]).collect())
                    .collect();
                json!({
                    "from": nt.from,
                    "to": nt.to,
                    "across_joint": nt.across_joint,
                    "matrix": rows,
                })
            })
            .collect();
        json!({
            "robot": model.name(),
            "dof": model.dof(),
            "joints": joints,
            "objects": objects,
            "cuts": cuts,
            "arms": arms,
            "u_matrices": u,
        })
    }

    /// Graphviz DOT: objects as boxes, joints as ellipses, cuts as labelled edges.
    pub fn to_dot(&self, model: &Model) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "digraph \"{}\" {{", escape(model.name()));
        s.push_str("  rankdir=TB;\n");
        for n in self.graph.node_indices() {
            let (shape, label) = match &self.graph[n] {
                Subsystem::Object { name, .. } => ("box", name.as_str()),
                Subsystem::Joint { name, .. } => ("ellipse", name.as_str()),
            };
            let _ = writeln!(
                s,
                "  n{} [shape={shape}, label=\"{}\"];",
                n.index(),
                escape(label)
            );
        }
        for e in self.graph.edge_indices() {
            if let Some((a, b)) = self.graph.edge_endpoints(e) {
                let _ = writeln!(
                    s,
                    "  n{} -> n{} [label=\"{}\"];",
                    a.index(),
                    b.index(),
                    escape(&self.graph[e].name)
                );
            }
        }
        s.push_str("}\n");
        s
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Numbers in listings: round-off below 1e-12 shown as 0, at most 6 significant decimals.
pub fn fmt_num(x: f64) -> String {
    let x = if x.abs() < 1e-12 { 0.0 } else { x };
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn find_arms(model: &Model) -> Vec<Arm> {
    let bodies = model.bodies();
    let mut arms = Vec::new();
    // An arm starts at every child of the root or of a branching body (more than one child).
    for (b, body) in bodies.iter().enumerate() {
        if b != 0 && body.children.len() < 2 {
            continue;
        }
        for &start in &body.children {
            let mut joints = vec![start - 1];
            let mut tip = start;
            while bodies[tip].children.len() == 1 {
                tip = bodies[tip].children[0];
                joints.push(tip - 1);
            }
            if bodies[tip].children.is_empty() {
                let tip_frame = *bodies[tip].links.last().unwrap_or(&0);
                arms.push(Arm {
                    joints,
                    root_body: b,
                    tip_body: tip,
                    tip_frame,
                });
            }
        }
    }
    arms.sort_by_key(|a| a.joints[0]);
    arms
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_formatting() {
        assert_eq!(fmt_num(1e-17), "0");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(0.25), "0.25");
        assert_eq!(fmt_num(-3.0), "-3");
    }
}
