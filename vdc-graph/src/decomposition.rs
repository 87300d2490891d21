//! The virtual decomposition: a directed graph of subsystems joined by cutting points.
//!
//! Nodes are subsystems — an *object* per rigid body, a *joint* per movable joint. Edges are cutting
//! points, directed from the driving subsystem to the driven one, each with its frame. As in the paper,
//! joint `j` has the cut `T_j` on its parent body (driving cut of that body, driven cut of the joint) and
//! `B_j` on its child body (driving cut of the joint, driven cut of the body). Node and edge order is the
//! model's depth-first order, fixed here rather than left to the graph library, and every export lists
//! things in that order.

use std::fmt::Write as _;

use nalgebra::{Dim, Matrix, RawStorage};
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

/// An arm as people name one: a serial chain of movable joints from the root or a branching body to a
/// leaf body, or to a branching body that carries a hand.
///
/// The tree is first cut into *chains*: maximal runs of joints from the root or a branching body (one
/// with two or more child bodies) down to a leaf or to the next branching body. A chain that ends at a
/// leaf is an arm. A chain that ends at a branching body `W` is an arm carrying a hand when the whole
/// subtree below `W` is small beside the chain (see [`Arm::is_hand_of`]); the subtree's joints are then
/// that arm's [`Arm::hand`] and none of them forms an arm of its own. Otherwise the chain is a trunk
/// (a torso lift, a waist): it belongs to no arm, and the chains below it are considered in turn.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// A name for listings, figure file names and legends, unique among the robot's arms: the common
    /// prefix of the joint names without a trailing digit, separator or `joint` (`panda_joint1..7` →
    /// `panda`, `arm_1_joint..arm_7_joint` → `arm`), for a one-joint arm its joint name without a
    /// trailing `joint` (`wheel_right_joint` → `wheel_right`); when no prefix is left, `arm` for a robot's
    /// only arm, else the tip body's link name. Characters other than ASCII letters, digits, `-`, `_` and
    /// `.` become `_`; a name already taken gets `_2`, `_3`, ….
    pub name: String,
    /// Joint indices from root to tip.
    pub joints: Vec<usize>,
    /// The body the arm starts from.
    pub root_body: usize,
    /// The body at the tip: a leaf, or the wrist that carries the hand.
    pub tip_body: usize,
    /// Index into [`Model::frames`] of the arm's end-effector frame: the last link welded to the tip body,
    /// or the tip body's own frame.
    pub tip_frame: usize,
    /// The joints of the hand below the tip (fingers, a gripper), in model order; empty for an arm that
    /// ends at a leaf.
    pub hand: Vec<usize>,
}

/// A hand moves at most this fraction of the mass of the arm that carries it.
pub const HAND_MASS_FRACTION: f64 = 0.5;

impl Arm {
    /// The rule that makes the subtree below a chain's branching tip a hand rather than more arms: the
    /// subtree is both lighter and shorter than the chain.
    ///
    /// - mass: `m_hand ≤ HAND_MASS_FRACTION · m_chain`, with `m_hand` the mass of every body below the tip
    ///   and `m_chain` the mass of the bodies the chain's joints drive (the tip included);
    /// - reach: `r_hand < r_chain`, with `r_chain` the path length from the chain's root body to its tip
    ///   through the joint origins at `q = 0`, and `r_hand` the longest such path from the tip to a body
    ///   below it.
    ///
    /// Fingers and grippers pass both on every robot tried (a 7-joint arm of 10 kg and 0.9 m carrying
    /// 0.6 kg of fingers within 0.2 m); a torso lift or a waist carrying arms fails both, since arms
    /// weigh and reach more than the trunk below them. A description without masses is decided by the
    /// reach alone.
    pub fn is_hand_of(hand_mass: f64, hand_reach: f64, chain_mass: f64, chain_reach: f64) -> bool {
        hand_mass <= HAND_MASS_FRACTION * chain_mass && hand_reach < chain_reach
    }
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

impl NamedTransform {
    /// The matrix's title in listings: `^{A}U_{B} (constant, both frames on one body)` or
    /// `^{A}U_{B} (across the joint, depends on q)`.
    pub fn u_matrix_title(&self) -> String {
        let kind = if self.across_joint {
            "across the joint, depends on q"
        } else {
            "constant, both frames on one body"
        };
        format!("^{{{}}}U_{{{}}} ({kind})", self.from, self.to)
    }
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
            // ^{T}T_{B}(q): a rotation about the axis or a translation along it.
            let q = q.get(j).copied().unwrap_or(0.0);
            let transform = if joint.kind == crate::description::JointKind::Prismatic {
                Transform::translation(joint.axis * q)
            } else {
                Transform::rotation_about(&joint.axis, q)
            };
            out.push(NamedTransform {
                from: format!("T_{}", joint.name),
                to: format!("B_{}", joint.name),
                across_joint: true,
                transform,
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
        s.push_str(&self.arms_text(model));
        s
    }

    /// The arms as listed by [`Decomposition::to_text`]: per arm its name, root and tip bodies, tip frame,
    /// joints and hand joints.
    pub fn arms_text(&self, model: &Model) -> String {
        let joint_list = |joints: &[usize]| {
            joints
                .iter()
                .map(|&j| model.joints()[j].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut s = String::from("arms (root -> tip):\n");
        for (i, arm) in self.arms.iter().enumerate() {
            let _ = writeln!(
                s,
                "  {i:>3} {}: {} -> {}, tip frame {}: {}",
                arm.name,
                model.bodies()[arm.root_body].name,
                model.bodies()[arm.tip_body].name,
                model.frames()[arm.tip_frame].name,
                joint_list(&arm.joints),
            );
            if !arm.hand.is_empty() {
                let _ = writeln!(
                    s,
                    "      hand ({} joints): {}",
                    arm.hand.len(),
                    joint_list(&arm.hand)
                );
            }
        }
        s
    }

    /// The JSON export: `robot`, `joints` (internal order), `objects`, `cuts`, `arms` (each
    /// `{"name", "joints", "root", "tip", "tip_frame", "hand"}`) and `u_matrices` at `q` (joints beyond
    /// its length at 0).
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
        let names = |joints: &[usize]| -> Vec<Value> {
            joints
                .iter()
                .map(|&j| Value::String(model.joints()[j].name.clone()))
                .collect()
        };
        let arms: Vec<Value> = self
            .arms
            .iter()
            .map(|arm| {
                json!({
                    "name": arm.name,
                    "joints": names(&arm.joints),
                    "root": model.bodies()[arm.root_body].name,
                    "tip": model.bodies()[arm.tip_body].name,
                    "tip_frame": model.frames()[arm.tip_frame].name,
                    "hand": names(&arm.hand),
                })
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

/// A matrix as right-aligned columns of [`fmt_num`] numbers, one row per line, each line indented.
pub fn format_matrix<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
    indent: &str,
) -> String {
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| fmt_num(m[(r, c)])).collect())
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    let mut s = String::new();
    for row in cells {
        s.push_str(indent);
        s.push('[');
        for (c, cell) in row.iter().enumerate() {
            let sep = if c == 0 { "" } else { "  " };
            let _ = write!(s, "{sep}{cell:>width$}");
        }
        s.push_str("]\n");
    }
    s
}

/// A maximal serial run of joints from `root_body` (the root or a branching body) to `tip_body` (a leaf or
/// the next branching body).
struct Chain {
    root_body: usize,
    joints: Vec<usize>,
    tip_body: usize,
}

/// Every chain of the tree, in depth-first order of its first joint.
fn chains(model: &Model) -> Vec<Chain> {
    let bodies = model.bodies();
    let mut out = Vec::new();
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
            out.push(Chain {
                root_body: b,
                joints,
                tip_body: tip,
            });
        }
    }
    out.sort_by_key(|c| c.joints[0]);
    out
}

/// Per body: the total mass of its subtree, the number of bodies in it (the subtree of `b` is the
/// contiguous range `b .. b + size` of the depth-first order), and the path length from the root
/// through the joint origins at `q = 0`.
struct TreeMeasures {
    subtree_mass: Vec<f64>,
    subtree_size: Vec<usize>,
    path_length: Vec<f64>,
}

impl TreeMeasures {
    fn new(model: &Model) -> TreeMeasures {
        let bodies = model.bodies();
        let n = bodies.len();
        let mut subtree_mass: Vec<f64> = bodies.iter().map(|b| b.inertial.mass).collect();
        let mut subtree_size = vec![1; n];
        // Children come after their parent in the depth-first order: a backward loop sums subtrees.
        for b in (1..n).rev() {
            if let Some(p) = bodies[b].parent {
                subtree_mass[p] += subtree_mass[b];
                subtree_size[p] += subtree_size[b];
            }
        }
        let mut path_length = vec![0.0; n];
        for (j, joint) in model.joints().iter().enumerate() {
            path_length[j + 1] =
                path_length[joint.parent_body] + joint.placement.translation.norm();
        }
        TreeMeasures {
            subtree_mass,
            subtree_size,
            path_length,
        }
    }

    /// Mass of everything below `body` (itself excluded).
    fn mass_below(&self, model: &Model, body: usize) -> f64 {
        self.subtree_mass[body] - model.bodies()[body].inertial.mass
    }

    /// Longest path from `body` to a body below it.
    fn reach_below(&self, body: usize) -> f64 {
        let range = body..body + self.subtree_size[body];
        self.path_length[range]
            .iter()
            .map(|l| l - self.path_length[body])
            .fold(0.0, f64::max)
    }
}

fn find_arms(model: &Model) -> Vec<Arm> {
    let measures = TreeMeasures::new(model);
    let bodies = model.bodies();
    // Bodies whose chains are already part of an arm's hand (the wrist carrying the hand included).
    let mut covered = vec![false; bodies.len()];
    let mut arms = Vec::new();
    for chain in chains(model) {
        if covered[chain.root_body] {
            continue;
        }
        let tip = chain.tip_body;
        let mut hand = Vec::new();
        if !bodies[tip].children.is_empty() {
            let chain_mass: f64 = chain
                .joints
                .iter()
                .map(|&j| bodies[j + 1].inertial.mass)
                .sum();
            let chain_reach = measures.path_length[tip] - measures.path_length[chain.root_body];
            let is_hand = Arm::is_hand_of(
                measures.mass_below(model, tip),
                measures.reach_below(tip),
                chain_mass,
                chain_reach,
            );
            if !is_hand {
                continue; // a trunk: the chains below it are judged on their own
            }
            covered[tip] = true;
            for b in tip + 1..tip + measures.subtree_size[tip] {
                covered[b] = true;
                hand.push(b - 1);
            }
        }
        arms.push(Arm {
            name: String::new(),
            joints: chain.joints,
            root_body: chain.root_body,
            tip_body: tip,
            tip_frame: *bodies[tip].links.last().unwrap_or(&0),
            hand,
        });
    }
    name_arms(model, &mut arms);
    arms
}

/// Gives each arm its [`Arm::name`].
fn name_arms(model: &Model, arms: &mut [Arm]) {
    let prefixes: Vec<Option<String>> = arms
        .iter()
        .map(|arm| {
            let names: Vec<&str> = arm
                .joints
                .iter()
                .map(|&j| model.joints()[j].name.as_str())
                .collect();
            joint_prefix(&names).filter(|p| p.chars().count() >= 2)
        })
        .collect();
    let only = arms.len() == 1;
    let mut taken: Vec<String> = Vec::with_capacity(arms.len());
    for (i, arm) in arms.iter_mut().enumerate() {
        // A prefix two arms share (`L` of Romeo's left leg and left arm) names neither.
        let shared = |p: &String| prefixes.iter().filter(|q| q.as_ref() == Some(p)).count() > 1;
        let base = match &prefixes[i] {
            Some(prefix) if !shared(prefix) => prefix.clone(),
            _ if only => "arm".to_string(),
            _ => link_stem(&model.bodies()[arm.tip_body].name),
        };
        let base: String = base
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let mut name = base.clone();
        let mut k = 2;
        while taken.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        taken.push(name.clone());
        arm.name = name;
    }
}

/// A link name without a trailing "link" (any case) and separator: `HeadRollLink` → `HeadRoll`,
/// `l_wrist` unchanged.
fn link_stem(name: &str) -> String {
    let separators = ['_', '-', '.', ' '];
    let lower = name.to_ascii_lowercase();
    let stem = if lower.ends_with("link") && name.len() > 4 {
        name[..name.len() - 4].trim_end_matches(separators)
    } else {
        name
    };
    if stem.is_empty() { name } else { stem }.to_string()
}

/// The common prefix of joint names without a trailing "joint", digits (for several joints) or
/// separator: `left_joint1..3` → `left`, `arm_1_joint..` → `arm`, one `wheel_joint` → `wheel`.
fn joint_prefix(names: &[&str]) -> Option<String> {
    let first = names.first()?;
    let mut len = first.len();
    for n in &names[1..] {
        len = len.min(
            first
                .bytes()
                .zip(n.bytes())
                .take_while(|(a, b)| a == b)
                .count(),
        );
    }
    while !first.is_char_boundary(len) {
        len -= 1;
    }
    let separators = ['_', '-', '.', ' '];
    let mut prefix = &first[..len];
    if names.len() > 1 {
        prefix = prefix.trim_end_matches(|c: char| c.is_ascii_digit());
    }
    prefix = prefix.trim_end_matches(separators);
    prefix = prefix.strip_suffix("joint").unwrap_or(prefix);
    prefix = prefix.trim_end_matches(separators);
    (!prefix.is_empty()).then(|| prefix.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::{Inertial, JointSpec, RobotBuilder};

    /// A lift carrying a two-link arm whose wrist carries a two-finger gripper, and a one-joint head.
    fn arm_with_gripper(finger_mass: f64, finger_offset: f64) -> Model {
        let rod = |m: f64| Inertial::solid_cylinder(m, [0.0, 0.0, 0.15], 0.03, 0.3);
        RobotBuilder::new("gripper_arm")
            .link("base")
            .body(
                "trunk",
                Inertial::solid_box(20.0, [0.0; 3], [0.3, 0.3, 0.5]),
            )
            .body("upper", rod(3.0))
            .body("wrist", rod(2.0))
            .body(
                "finger_a",
                Inertial::point_mass(finger_mass, [0.0, 0.0, 0.02]),
            )
            .body(
                "finger_b",
                Inertial::point_mass(finger_mass, [0.0, 0.0, 0.02]),
            )
            .body("head", rod(1.0))
            .prismatic(
                "lift_joint",
                "base",
                "trunk",
                JointSpec::new().limits(0.0, 0.3),
            )
            .revolute(
                "arm_joint1",
                "trunk",
                "upper",
                JointSpec::new().xyz([0.0, 0.2, 0.4]).axis([0.0, 1.0, 0.0]),
            )
            .revolute(
                "arm_joint2",
                "upper",
                "wrist",
                JointSpec::new().xyz([0.0, 0.0, 0.3]).axis([0.0, 1.0, 0.0]),
            )
            .prismatic(
                "finger_a_joint",
                "wrist",
                "finger_a",
                JointSpec::new()
                    .xyz([0.0, 0.02, finger_offset])
                    .axis([0.0, 1.0, 0.0]),
            )
            .prismatic(
                "finger_b_joint",
                "wrist",
                "finger_b",
                JointSpec::new()
                    .xyz([0.0, -0.02, finger_offset])
                    .axis([0.0, 1.0, 0.0]),
            )
            .revolute(
                "head_joint",
                "trunk",
                "head",
                JointSpec::new().xyz([0.0, 0.0, 0.5]),
            )
            .build()
            .unwrap()
    }

    #[test]
    fn a_gripper_belongs_to_the_arm_it_hangs_from() {
        let model = arm_with_gripper(0.05, 0.3);
        let d = Decomposition::new(&model);
        let names: Vec<&str> = d.arms().iter().map(|a| a.name.as_str()).collect();
        // The lift is a trunk: it carries more than half its mass and reaches farther than itself.
        assert_eq!(names, ["arm", "head"]);
        let arm = &d.arms()[0];
        assert_eq!(arm.joints, [1, 2]);
        assert_eq!(model.bodies()[arm.tip_body].name, "wrist");
        assert_eq!(arm.hand, [3, 4]);
        assert!(d.arms()[1].hand.is_empty());
        let json = d.to_json(&model, &[]);
        assert_eq!(json["arms"][0]["tip"], "wrist");
        assert_eq!(json["arms"][0]["hand"][1], "finger_b_joint");
        assert!(
            d.to_text(&model)
                .contains("hand (2 joints): finger_a_joint, finger_b_joint")
        );
    }

    #[test]
    fn heavy_or_long_branches_are_arms_of_their_own() {
        // Fingers of 3 kg each outweigh half of the 5 kg arm: two arms, and the arm is a trunk.
        let heavy = arm_with_gripper(3.0, 0.3);
        let d = Decomposition::new(&heavy);
        let names: Vec<&str> = d.arms().iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["finger_a", "finger_b", "head"]);
        // Light fingers mounted 0.8 m out reach farther than the 0.7 m arm: arms of their own too.
        let long = arm_with_gripper(0.05, 0.8);
        assert_eq!(Decomposition::new(&long).arms().len(), 3);
    }

    #[test]
    fn arm_names_from_prefixes_and_tips() {
        assert_eq!(
            joint_prefix(&["left_joint1", "left_joint2"]).unwrap(),
            "left"
        );
        assert_eq!(
            joint_prefix(&["arm_1_joint", "arm_7_joint"]).unwrap(),
            "arm"
        );
        assert_eq!(
            joint_prefix(&["panda_joint1", "panda_joint7"]).unwrap(),
            "panda"
        );
        assert_eq!(joint_prefix(&["wheel_right_joint"]).unwrap(), "wheel_right");
        assert_eq!(joint_prefix(&["shoulder_pan", "elbow"]), None);
        assert_eq!(link_stem("HeadRollLink"), "HeadRoll");
        assert_eq!(link_stem("wrist_3_link"), "wrist_3");
        assert_eq!(link_stem("link"), "link");
        assert_eq!(link_stem("l_wrist"), "l_wrist");
    }

    #[test]
    fn number_formatting() {
        assert_eq!(fmt_num(1e-17), "0");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(0.25), "0.25");
        assert_eq!(fmt_num(-3.0), "-3");
    }
}
