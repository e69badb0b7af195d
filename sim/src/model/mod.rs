//! The paper's model of the manipulator: the kinematics (8)–(11), the chained form of
//! Theorem 1 and Corollary 1, and the Taylor-mode jets that give the chained form's derivatives
//! exactly.

pub mod chained;
pub mod jet;
pub mod kinematics;
