//! Elastic materials and the effective moduli of a contact pair.

use serde::Deserialize;
use thiserror::Error;

/// A material that is not physically valid.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MaterialError {
    /// A value outside its physical range.
    #[error(
        "material `{material}`: {field} = {} is outside the allowed range {allowed}",
        crate::text::number(*.value)
    )]
    Range {
        /// Material name.
        material: String,
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Allowed range, written out.
        allowed: &'static str,
    },
    /// A name that messages could not show.
    #[error("material name `{0}` must hold a visible character (it names the material in messages and reports)")]
    Name(String),
}

impl MaterialError {
    /// The field the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            Self::Range { field, .. } => field,
            Self::Name(_) => "name",
        }
    }
}

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name, for messages.
    pub name: String,
    /// Young's modulus E [Pa].
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Density [kg/m³].
    pub density_kg_m3: f64,
    /// Shear strength used as the limit on the maximum (Tresca) shear stress [Pa].
    pub shear_strength_pa: f64,
}

impl Material {
    /// SUJ2 bearing steel (JIS G4805, ≈ AISI 52100): E = 208 GPa, ν = 0.3, ρ = 7830 kg/m³,
    /// shear strength 700 MPa as used by the paper (Section IV-B).
    pub fn suj2() -> Self {
        Self {
            name: "suj2".into(),
            youngs_modulus_pa: 208e9,
            poisson_ratio: 0.3,
            density_kg_m3: 7830.0,
            shear_strength_pa: 700e6,
        }
    }

    /// A shipped material by name.
    pub fn by_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "suj2" => Some(Self::suj2()),
            _ => None,
        }
    }

    /// Checks the physical ranges of engineering solids: E ∈ [1 MPa, 10 TPa], 0 ≤ ν < 0.5 (the
    /// range of Kalker's creep table, which the traction law reads; below 0 its interpolation
    /// in ν gives a negative C₂₃, found by fuzzing),
    /// ρ ∈ [1, 1e5] kg/m³, strength ∈ [1 kPa, 1 TPa]. (Outside them Hertz results leave f64's
    /// range; fuzzing found E = 1e-312 Pa giving an infinite patch.) The name must not be blank.
    pub fn validate(&self) -> Result<(), MaterialError> {
        if self.name.trim().is_empty() {
            return Err(MaterialError::Name(self.name.clone()));
        }
        let bad = |field, value, allowed| {
            Err(MaterialError::Range {
                material: self.name.clone(),
                field,
                value,
                allowed,
            })
        };
        if !(1e6..=1e13).contains(&self.youngs_modulus_pa) {
            return bad(
                "youngs_modulus_pa",
                self.youngs_modulus_pa,
                "[1e6, 1e13] Pa",
            );
        }
        if !(self.poisson_ratio >= 0.0 && self.poisson_ratio < 0.5) {
            return bad("poisson_ratio", self.poisson_ratio, "[0, 0.5)");
        }
        if !(1.0..=1e5).contains(&self.density_kg_m3) {
            return bad("density_kg_m3", self.density_kg_m3, "[1, 1e5] kg/m³");
        }
        if !(1e3..=1e12).contains(&self.shear_strength_pa) {
            return bad(
                "shear_strength_pa",
                self.shear_strength_pa,
                "[1e3, 1e12] Pa",
            );
        }
        Ok(())
    }

    /// Shear modulus G = E / (2(1 + ν)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Effective moduli of two bodies in contact (Johnson 1985, §3.4, §7.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModuli {
    /// E* with 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂ [Pa].
    pub e_star: f64,
    /// Mindlin's G* with 1/G* = (2 − ν₁)/G₁ + (2 − ν₂)/G₂ [Pa] (tangential stiffness 8G*a).
    pub g_star: f64,
    /// Combined shear modulus G = 2G₁G₂/(G₁ + G₂) [Pa] (Kalker's creep coefficients).
    pub g_combined: f64,
    /// Series torsional modulus Ĝ with 1/Ĝ = 1/G₁ + 1/G₂ [Pa] (torsional stiffness 16Ĝa³/3).
    pub g_series: f64,
    /// Mean Poisson ratio (ν₁ + ν₂)/2, used by the stress kernels.
    pub poisson_ratio: f64,
}

impl ContactModuli {
    /// Moduli of the pair (`a`, `b`).
    pub fn new(a: &Material, b: &Material) -> Self {
        let (ga, gb) = (a.shear_modulus(), b.shear_modulus());
        Self {
            e_star: 1.0
                / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus_pa
                    + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus_pa),
            g_star: 1.0 / ((2.0 - a.poisson_ratio) / ga + (2.0 - b.poisson_ratio) / gb),
            g_combined: 2.0 * ga * gb / (ga + gb),
            g_series: 1.0 / (1.0 / ga + 1.0 / gb),
            poisson_ratio: 0.5 * (a.poisson_ratio + b.poisson_ratio),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steel_on_steel_moduli_follow_the_textbook_forms() {
        let s = Material::suj2();
        let m = ContactModuli::new(&s, &s);
        assert!((m.e_star - 208e9 / (2.0 * 0.91)).abs() < 1.0);
        // Mindlin ratio k_t/k_n = 8G*a/(2E*a) = 2(1−ν)/(2−ν)
        assert!((4.0 * m.g_star / m.e_star - 2.0 * 0.7 / 1.7).abs() < 1e-12);
        assert!((m.g_combined - s.shear_modulus()).abs() < 1e-3);
    }

    #[test]
    fn invalid_poisson_ratio_is_rejected() {
        let mut s = Material::suj2();
        s.poisson_ratio = 0.5;
        assert!(s.validate().is_err());
        s.poisson_ratio = -1.0;
        assert!(s.validate().is_err());
    }
}
