//! The plant-specific columns of a run's trace, typed: a name for the file, a unit, and what
//! the column holds, so that a consumer (a viewer, a plot) reads the kind rather than parsing
//! the name.

/// What a trace column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// The normal force of contact `contact` (0…4: IW, SW₁, OW₁, OW₂, SW₂) of gear `gear`
    /// (0-based) [N].
    NormalForce {
        /// Gear (0-based).
        gear: usize,
        /// Contact index.
        contact: usize,
    },
    /// The slip speed of that contact [m/s].
    SlipSpeed {
        /// Gear (0-based).
        gear: usize,
        /// Contact index.
        contact: usize,
    },
    /// The torque motor `motor` applies (0: joint 1, u₁; 1: the input wheel, u₂) [N·m].
    MotorTorque {
        /// Motor index.
        motor: usize,
    },
}

/// One plant-specific trace column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TraceColumn {
    /// The header in `trace.csv`, e.g. `g1_OW1_normal_n`, `motor2_torque_nm`.
    pub name: String,
    /// SI unit, e.g. `N`, `m/s`, `N·m`.
    pub unit: &'static str,
    /// What it holds.
    pub kind: ColumnKind,
}
