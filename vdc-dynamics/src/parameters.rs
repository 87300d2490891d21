//! Where each adapted parameter sits in the controller's vector θ (theory note §2.2, paper eq. 10).
//!
//! θ holds the parameters of every non-root body, in the order of the joints that drive them, then the
//! actuator parameters of every joint: `[θ_1 … θ_n, θ_a1 … θ_an]`. A body block has 13 entries (Zhu's)
//! or 10 (physical); both begin with the mass `m` and the first moment (3 entries), the rest are the second
//! moments. A joint block is `[I_m, k_c]`, or `[I_m, k_c, b]` with viscous friction. [`ParameterLayout`]
//! is the one place this arithmetic is written.

use std::ops::Range;

use crate::actuator::Actuator;
use crate::rigid_body::{PHYSICAL_PARAMETERS, RigidBodyInertia, ZHU_PARAMETERS};
use crate::robot::Robot;

/// Which linear parameterization of each body's dynamics the controller adapts. Default: [`Parameterization::Zhu13`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parameterization {
    /// Zhu's 13 parameters per body (the VDC literature's choice).
    #[default]
    Zhu13,
    /// The 10 physical parameters `m, m c, I_O` (theory note §2.2, momentum-form C).
    Physical10,
}

impl Parameterization {
    /// Parameters per body.
    #[allow(clippy::len_without_is_empty)] // a count of parameters, never empty
    pub fn len(self) -> usize {
        match self {
            Parameterization::Zhu13 => ZHU_PARAMETERS,
            Parameterization::Physical10 => PHYSICAL_PARAMETERS,
        }
    }

    /// The names of a body's parameters, in their order in θ.
    pub fn names(self) -> &'static [&'static str] {
        match self {
            Parameterization::Zhu13 => &ZHU_PARAMETER_NAMES,
            Parameterization::Physical10 => &PHYSICAL_PARAMETER_NAMES,
        }
    }

    /// A body's parameter values in this parameterization, appended to `out`.
    pub fn extend_values(self, inertia: &RigidBodyInertia, out: &mut Vec<f64>) {
        match self {
            Parameterization::Zhu13 => out.extend_from_slice(inertia.zhu_parameters().as_slice()),
            Parameterization::Physical10 => {
                out.extend_from_slice(inertia.physical_parameters().as_slice())
            }
        }
    }
}

/// Names of Zhu's 13 body parameters, in the controller's order (theory note §2.2).
pub const ZHU_PARAMETER_NAMES: [&str; 13] = [
    "m",
    "m*rx",
    "m*ry",
    "m*rz",
    "m*rx^2",
    "m*ry^2",
    "m*rz^2",
    "m*rx*ry-Ixy",
    "m*rx*rz-Ixz",
    "m*ry*rz-Iyz",
    "Ixx",
    "Iyy",
    "Izz",
];

/// Names of the 10 physical body parameters, in the controller's order (inertia about the body origin).
pub const PHYSICAL_PARAMETER_NAMES: [&str; 10] = [
    "m", "m*cx", "m*cy", "m*cz", "Ixx_O", "Iyy_O", "Izz_O", "Ixy_O", "Ixz_O", "Iyz_O",
];

/// Names of a joint's actuator parameters, in the controller's order.
pub const ACTUATOR_PARAMETER_NAMES: [&str; 3] = ["rotor_inertia", "coulomb", "viscous"];

/// The layout of θ for `joints` joints: body blocks of [`ParameterLayout::per_body`] entries, then
/// joint blocks of [`ParameterLayout::per_joint`]. Body blocks are addressed by the joint `j` that drives
/// the body (model body `j + 1`), so every index runs over `0..joints`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParameterLayout {
    parameterization: Parameterization,
    joints: usize,
    per_joint: usize,
}

impl ParameterLayout {
    /// The layout for `joints` joints, with a viscous column per joint or not.
    pub fn new(parameterization: Parameterization, joints: usize, viscous: bool) -> Self {
        Self {
            parameterization,
            joints,
            per_joint: if viscous { 3 } else { 2 },
        }
    }

    /// The body parameterization.
    pub fn parameterization(&self) -> Parameterization {
        self.parameterization
    }

    /// Number of joints (and of driven bodies).
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Parameters per body: 13 or 10.
    pub fn per_body(&self) -> usize {
        self.parameterization.len()
    }

    /// Actuator parameters per joint: 2, or 3 with viscous friction.
    pub fn per_joint(&self) -> usize {
        self.per_joint
    }

    /// Total length of θ: `n (P + P_a)`.
    #[allow(clippy::len_without_is_empty)] // a robot has at least one joint
    pub fn len(&self) -> usize {
        self.joints * (self.per_body() + self.per_joint)
    }

    /// The block of the body joint `j` drives: `j P .. (j + 1) P`.
    pub fn body(&self, j: usize) -> Range<usize> {
        let p = self.per_body();
        j * p..(j + 1) * p
    }

    /// Index of the mass of the body joint `j` drives (first in both parameterizations).
    pub fn mass(&self, j: usize) -> usize {
        self.body(j).start
    }

    /// The first moment `m r` (or `m c`) of the body joint `j` drives: three entries after the mass.
    pub fn first_moment(&self, j: usize) -> Range<usize> {
        let start = self.mass(j) + 1;
        start..start + 3
    }

    /// The second moments of the body joint `j` drives (Zhu: `m r_i r_k` and the inertia about the
    /// centre of mass; physical: the inertia about the body origin): the rest of its block.
    pub fn inertia(&self, j: usize) -> Range<usize> {
        self.first_moment(j).end..self.body(j).end
    }

    /// The actuator block of joint `j`: after every body block, `n P + j P_a ..`.
    pub fn actuator(&self, j: usize) -> Range<usize> {
        let start = self.joints * self.per_body() + j * self.per_joint;
        start..start + self.per_joint
    }

    /// Index of joint `j`'s rotor inertia `I_m`.
    pub fn rotor_inertia(&self, j: usize) -> usize {
        self.actuator(j).start
    }

    /// Index of joint `j`'s Coulomb level `k_c`.
    pub fn coulomb(&self, j: usize) -> usize {
        self.actuator(j).start + 1
    }

    /// Index of joint `j`'s viscous coefficient `b`, when the layout has that column.
    pub fn viscous(&self, j: usize) -> Option<usize> {
        (self.per_joint == 3).then(|| self.actuator(j).start + 2)
    }

    /// The actuator parameter values of `actuator` in this layout's joint block.
    pub fn actuator_values(&self, actuator: &Actuator) -> impl Iterator<Item = f64> + use<> {
        let all = [actuator.rotor_inertia, actuator.coulomb, actuator.viscous];
        all.into_iter().take(self.per_joint)
    }

    /// Every parameter of `robot` (its inertias and actuators) in this layout's order.
    pub fn values(&self, robot: &Robot) -> Vec<f64> {
        let mut values = Vec::with_capacity(self.len());
        for inertia in robot.inertias().iter().skip(1) {
            self.parameterization.extend_values(inertia, &mut values);
        }
        for actuator in robot.actuators() {
            values.extend(self.actuator_values(actuator));
        }
        values
    }

    /// The name of parameter `i` and the subsystem that owns it: body block `j` belongs to subsystem
    /// `j` (the body joint `j` drives), joint block `j` to subsystem `n + j`. `None` past the end.
    pub fn describe(&self, i: usize) -> Option<(&'static str, usize)> {
        let (p, bodies) = (self.per_body(), self.joints * self.per_body());
        if i < bodies {
            Some((self.parameterization.names()[i % p], i / p))
        } else if i < self.len() {
            let k = i - bodies;
            let name = ACTUATOR_PARAMETER_NAMES[k % self.per_joint];
            Some((name, self.joints + k / self.per_joint))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Offsets written out by hand for two joints of each layout.
    #[test]
    fn blocks_follow_each_other_body_by_body_then_joint_by_joint() {
        let zhu = ParameterLayout::new(Parameterization::Zhu13, 2, true);
        assert_eq!(zhu.len(), 2 * 13 + 2 * 3);
        assert_eq!(zhu.body(1), 13..26);
        assert_eq!((zhu.mass(1), zhu.first_moment(1)), (13, 14..17));
        assert_eq!(zhu.inertia(1), 17..26);
        assert_eq!(zhu.actuator(1), 29..32);
        assert_eq!((zhu.rotor_inertia(1), zhu.coulomb(1)), (29, 30));
        assert_eq!(zhu.viscous(1), Some(31));
        let physical = ParameterLayout::new(Parameterization::Physical10, 2, false);
        assert_eq!(physical.len(), 2 * 10 + 2 * 2);
        assert_eq!(physical.inertia(0), 4..10);
        assert_eq!(physical.actuator(1), 22..24);
        assert_eq!(physical.viscous(0), None);
        assert_eq!(physical.describe(14), Some(("Ixx_O", 1)));
        assert_eq!(physical.describe(23), Some(("coulomb", 3)));
        assert_eq!(physical.describe(24), None);
        assert_eq!(zhu.describe(31), Some(("viscous", 3)));
    }
}
