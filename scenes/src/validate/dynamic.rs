//! The `[dynamic]` and `[rig]` tables: the dynamic plant's parameters, validated and compiled
//! into its model (whose allowable normal force bounds the preload).

use super::Validator;
use crate::scene::ArmSetup;
use crate::schema::{DynamicSpec, RigSpec};
use crate::SceneError;
use nhsim_contact::brush::{BrushLaw, MAX_STRIPS};
use nhsim_contact::geometry::RADIUS_RANGE_M;
use nhsim_contact::limits::small_patch_force_limit;
use nhsim_contact::text::{round_outward_to, significant};
use nhsim_contact::traction::LAW_FRICTION_RANGE;
use nhsim_contact::{BallOnWheel, Material, RimProfile};
use nhsim_sim::plant::dynamic::model::{
    largest_wheel_radius_m, smallest_ball_radius_m, wheel_width_limit_m,
};
use nhsim_sim::plant::dynamic::params::{
    DynamicParams, Integrator, LinkParams, Preload, RigParams, TractionModel,
};
use nhsim_sim::plant::dynamic::GearModel;
use nhsim_sim::Configuration;

/// The dynamic plant's compiled model and the trace interval [s].
pub(crate) fn dynamic(
    d: &DynamicSpec,
    rig: Option<&RigSpec>,
    arm: Option<&ArmSetup>,
    material: &Material,
    v: &Validator,
) -> Result<(GearModel, f64), SceneError> {
    let f = |k: &str| format!("dynamic.{k}");
    let pos = |k: &str, x: Option<f64>, default: f64| -> Result<f64, SceneError> {
        let x = x.unwrap_or(default);
        v.positive(&f(k), x)?;
        Ok(x)
    };
    // A closed physical range.
    let within = |k: &str, x: Option<f64>, default: f64, lo: f64, hi: f64| {
        let x = x.unwrap_or(default);
        v.range(&f(k), x, lo, hi, true).map(|_| x)
    };
    // A count written as a number: a whole number in lo..=hi.
    let whole_from = |k: &str,
                      x: Option<f64>,
                      default: usize,
                      lo: usize,
                      hi: usize|
     -> Result<usize, SceneError> {
        let x = x.unwrap_or(default as f64);
        v.range(&f(k), x, lo as f64, hi as f64, true)?;
        if x.fract() != 0.0 {
            return Err(v.err(
                &f(k),
                format!(
                    "must be a whole number (allowed: {lo}, {}, …, {hi})",
                    lo + 1
                ),
            ));
        }
        Ok(x as usize)
    };
    let whole =
        |k: &str, x: Option<f64>, default: usize, hi: usize| whole_from(k, x, default, 1, hi);
    let k_gears: Vec<f64> = match arm {
        Some(a) => a.gears.as_slice().to_vec(),
        None => vec![1.0, 1.0],
    };
    let mut p = DynamicParams::prototype_arm(&k_gears, 50.0);
    if let Some(a) = arm {
        if let Some(gt) = &a.gear_train {
            // The plant uses one wheel radius: the radii must give r_I/r_O = 1 at every gear.
            for (i, (ri, ro)) in gt.r_in_m.iter().zip(&gt.r_out_m).enumerate() {
                if (ri / ro - 1.0).abs() > 1e-12 {
                    return Err(v.err(
                        &format!("manipulator.gear_train.r_out_m[{i}]"),
                        "the dynamic plant needs r_in = r_out at every gear (set the ratios with eta1/eta2)",
                    ));
                }
            }
            p.eta1 = gt.eta1.clone();
            p.eta2 = gt.eta2.clone();
        }
    }
    p.dt_s = pos("dt_s", d.dt_s, 1e-5)?;
    // Shorter exact steps than 1e-7 s make a run of seconds take billions of them.
    v.range_ends(&f("dt_s"), p.dt_s, (1e-7, true), (1e-3, false))?;
    // The implicit integrator is the default; `exact` is the reference (README, Performance).
    p.integrator = match d.integrator {
        Some(crate::schema::IntegratorSpec::Exact) => Integrator::Exact,
        Some(crate::schema::IntegratorSpec::Implicit) | None => Integrator::Implicit,
    };
    // The encoders' and the law's sampling period: from 1 µs to 0.1 s (the prototype's passive
    // joints ring with a period of about 0.18 s; a slower loop would not see them).
    p.control_period_s = within("control_period_s", d.control_period_s, 1e-3, 1e-6, 0.1)?;
    p.newton_tolerance = d.newton_tolerance.unwrap_or(p.newton_tolerance);
    v.range(&f("newton_tolerance"), p.newton_tolerance, 1e-9, 0.1, true)?;
    p.newton_warm_start = d.newton_warm_start.unwrap_or(p.newton_warm_start);
    p.newton_chord = d.newton_chord.unwrap_or(p.newton_chord);
    p.newton_reuse = d.newton_reuse.unwrap_or(p.newton_reuse);
    p.slip_substeps = whole("slip_substeps", d.slip_substeps, p.slip_substeps, 64)?;
    // From 1 µrad/s (a step's rate change in steady motion is about 1e-5 rad/s) to 100 rad/s
    // (above any motor's speed limit: never).
    p.joint_rate_jump_radps = within(
        "joint_rate_jump_radps",
        d.joint_rate_jump_radps,
        p.joint_rate_jump_radps,
        1e-6,
        100.0,
    )?;
    p.exact_pgs_iterations = whole(
        "exact_pgs_iterations",
        d.exact_pgs_iterations,
        p.exact_pgs_iterations,
        256,
    )?;
    // The default step is at most the control period (a shorter period than the default step
    // shortens the step with it; a step given in the file must fit in the period).
    p.implicit_dt_s = d
        .implicit_dt_s
        .unwrap_or(p.implicit_dt_s.min(p.control_period_s));
    v.range(
        &f("implicit_dt_s"),
        p.implicit_dt_s,
        1e-7,
        p.control_period_s,
        true,
    )?;
    // 0: a row every step; up to 1000 s between rows.
    let trace = within("trace_interval_s", d.trace_interval_s, 1e-3, 0.0, 1e3)?;
    p.gravity_mps2 = d.gravity_mps2.unwrap_or(9.81);
    v.range(&f("gravity_mps2"), p.gravity_mps2, -100.0, 100.0, true)?;
    let g = &mut p.gear;
    let (r_lo, r_hi) = RADIUS_RANGE_M.into_inner();
    let radius = |k: &str, x: Option<f64>, default: f64| -> Result<f64, SceneError> {
        let x = x.unwrap_or(default);
        v.range(&f(k), x, r_lo, r_hi, true)?;
        Ok(x)
    };
    g.ball_radius_m = radius("ball_radius_m", d.ball_radius_m, 0.019)?;
    g.wheel_radius_m = radius("wheel_radius_m", d.wheel_radius_m, 0.010)?;
    g.rim = if d.flat_rim {
        if d.crown_radius_m.is_some() {
            return Err(v.err(
                &f("crown_radius_m"),
                "give either crown_radius_m or flat_rim = true",
            ));
        }
        RimProfile::Flat
    } else {
        let crown = radius("crown_radius_m", d.crown_radius_m, g.wheel_radius_m)?;
        // The crowned-rim geometry places the contact on a torus whose tube radius is the
        // crown radius; it holds the contact on the rim only up to the wheel's own radius.
        v.range(&f("crown_radius_m"), crown, r_lo, g.wheel_radius_m, true)
            .map_err(|_| {
                v.err(
                    &f("crown_radius_m"),
                    format!(
                        "{crown} m is outside the allowed range [{}, wheel_radius_m = {} m]: the crowned-rim geometry holds its contact on the rim only up to the wheel's radius (use flat_rim = true for a flatter rim)",
                        super::number(r_lo),
                        g.wheel_radius_m
                    ),
                )
            })?;
        RimProfile::Crowned {
            crown_radius_m: crown,
        }
    };
    g.wheel_width_m = d.wheel_width_m.unwrap_or(0.006);
    // The width sets the wheel's mass and inertia; narrower than 0.1 mm a wheel is thinner
    // than the Hertz patch it carries and too light for any time step.
    v.range(&f("wheel_width_m"), g.wheel_width_m, 1e-4, 1.0, true)?;
    // Wheels that would run into each other around the ball.
    let width_limit = wheel_width_limit_m(g.ball_radius_m);
    if g.wheel_width_m >= width_limit {
        return Err(v.err(
            &f("wheel_width_m"),
            format!(
                "{} m is outside the allowed range [1e-4, {} m): the two output wheels, 90° apart on the equator, run into each other near the polar axis once the width reaches twice the ball's radius ({} m)",
                super::number(g.wheel_width_m),
                super::number(width_limit),
                super::number(g.ball_radius_m)
            ),
        ));
    }
    // A cantilever from 0.1 N/mm to 10 N/µm. The preload is the spring's force before the
    // contacts' elastic approach, which a stiff spring gives back: at 1e7 N/m (a quarter of the
    // Hertz contact's 4e7 N/m at 50 N) the rig's contacts carry 33 N of a 50 N preload; far
    // stiffer (1e9) the spring, not the contact, is the stiff member and the gear runs wild.
    g.spring_stiffness_n_per_m = within(
        "spring_stiffness_n_per_m",
        d.spring_stiffness_n_per_m,
        1e5,
        1e2,
        1e7,
    )?;
    g.preload = match (d.preload_n, d.spacer_mm) {
        (Some(_), Some(_)) => {
            return Err(v.err(&f("spacer_mm"), "give either preload_n or spacer_mm"))
        }
        (Some(fp), None) => Preload::Force(pos("preload_n", Some(fp), 50.0)?),
        (None, Some(s)) => Preload::Spacer(pos("spacer_mm", Some(s), 0.5)? * 1e-3),
        (None, None) => Preload::Force(50.0),
    };
    p.contact.material = material.clone();
    p.contact.mu = d.mu.unwrap_or(0.1);
    let (mu_lo, mu_hi) = LAW_FRICTION_RANGE.into_inner();
    v.range(&f("mu"), p.contact.mu, mu_lo, mu_hi, true)?;
    // Gross slip is sliding faster than this creepage of the rolling speed: a creepage of 1
    // is sliding as fast as the surfaces roll, and above it gross slip could hide.
    p.contact.gross_slip_creepage = within(
        "gross_slip_creepage",
        d.gross_slip_creepage,
        0.01,
        1e-6,
        1.0,
    )?;
    // The closed-form law meets FASTSIM within 0.10 μN on a crowned rim's circular patch, on a
    // flat rim's ellipse only within 0.24 (docs/contact.md): there the brush, FASTSIM itself,
    // is the rig's default. An arm, whose contacts it would slow some hundred times, takes the
    // closed form unless it asks for the brush.
    use crate::schema::TractionLawSpec;
    let law = d.traction_law.unwrap_or(match (g.rim, arm) {
        (RimProfile::Flat, None) => TractionLawSpec::Brush,
        _ => TractionLawSpec::ClosedForm,
    });
    p.contact.traction = match law {
        TractionLawSpec::Brush => {
            // Below 2 strips or elements a brush has no interior; past 128 × 512 a contact's
            // state is a megabyte. The default is a grid whose creep under saturated spin is
            // FASTSIM's within 3 % (docs/contact.md).
            let (ns, ne) = BrushLaw::DEFAULT_GRID;
            let strips = whole_from("brush_strips", d.brush_strips, ns, 2, MAX_STRIPS)?;
            let elements = whole_from("brush_elements", d.brush_elements, ne, 2, 512)?;
            TractionModel::Brush { strips, elements }
        }
        TractionLawSpec::ClosedForm => {
            for (k, x) in [
                ("brush_strips", d.brush_strips),
                ("brush_elements", d.brush_elements),
            ] {
                if x.is_some() {
                    return Err(v.err(
                        &f(k),
                        "applies to the brush only: give traction_law = \"brush\" with it",
                    ));
                }
            }
            TractionModel::ClosedForm
        }
    };
    for (i, (k, x)) in [
        ("creep_c11", d.creep_c11),
        ("creep_c22", d.creep_c22),
        ("creep_c23", d.creep_c23),
        ("creep_c33", d.creep_c33),
    ]
    .into_iter()
    .enumerate()
    {
        // Kalker's table runs from 0.33 to 18 over its shapes and Poisson ratios.
        if let Some(c) = x {
            v.range(&f(k), c, 0.1, 100.0, true)?;
        }
        p.contact.creep_override[i] = x;
    }
    // Shafts from a soft coupling (1 mN·m/rad) to a solid steel shaft (1e5 N·m/rad), damped
    // up to 10 N·m·s/rad.
    p.shaft.stiffness_n_m_per_rad = within(
        "shaft_stiffness_n_m_per_rad",
        d.shaft_stiffness_n_m_per_rad,
        20.0,
        1e-3,
        1e5,
    )?;
    p.shaft.damping_n_m_s_per_rad = within(
        "shaft_damping_n_m_s_per_rad",
        d.shaft_damping_n_m_s_per_rad,
        2e-3,
        0.0,
        10.0,
    )?;
    // A gear train's backlash is arcminutes; past 10° the shaft's dead zone, not the gear,
    // would decide where the next joint is.
    let backlash = d.backlash_deg.unwrap_or(0.0);
    v.range(&f("backlash_deg"), backlash, 0.0, 10.0, true)?;
    p.shaft.backlash_rad = backlash.to_radians();
    // Links from 1 mm to 10 m and 0.1 g to 1000 kg (the prototype's: 0.12 m, 0.3 kg).
    let length = within("link_length_m", d.link_length_m, 0.12, 1e-3, 10.0)?;
    let mass = within("link_mass_kg", d.link_mass_kg, 0.3, 1e-4, 1e3)?;
    let link = LinkParams {
        length_m: length,
        mass_kg: mass,
        inertia_kg_m2: mass * length * length / 12.0,
    };
    p.links = vec![link; k_gears.len()];
    // Motors from 1 mN·m to 1 kN·m and from 0.01 to 1e4 rad/s (gear/rig's input wheel takes
    // 12 mN·m at 10 rad/s: a weaker motor saturates, which the summary flags).
    let torque = within(
        "motor_torque_limit_n_m",
        d.motor_torque_limit_n_m,
        2.0,
        1e-3,
        1e3,
    )?;
    let speed = within(
        "motor_speed_limit_radps",
        d.motor_speed_limit_radps,
        10.0,
        1e-2,
        1e4,
    )?;
    for m in [&mut p.joint_motor, &mut p.wheel_motor] {
        m.torque_limit_n_m = torque;
        m.speed_limit_radps = speed;
    }
    // An encoder coarser or noisier than 0.01 rad (0.57°) reads a 10° motion as a staircase.
    p.encoders.resolution_rad = within(
        "encoder_resolution_rad",
        d.encoder_resolution_rad,
        0.0,
        0.0,
        0.01,
    )?;
    p.encoders.noise_rad = within("encoder_noise_rad", d.encoder_noise_rad, 0.0, 0.0, 0.01)?;
    // As `nhsim contact` takes it; the allowable force goes as 1/S³.
    p.safety_factor = within("safety_factor", d.safety_factor, 1.0, 0.1, 100.0)?;
    if let Some(r) = rig {
        // At ±90° the ideal ratio cos α is 0 and the ratio error is not defined; within a
        // degree of it, it divides by less than 0.0175.
        v.range("rig.alpha_deg", r.alpha_deg, -89.0, 89.0, true)?;
        v.range(
            "rig.input_speed_radps",
            r.input_speed_radps,
            -1e3,
            1e3,
            true,
        )?;
        if r.input_speed_radps.abs() < 1e-3 {
            return Err(v.err(
                "rig.input_speed_radps",
                format!(
                    "{} rad/s: the ratio ω_OW/ρ is measured against it, so |ρ| must be at least 1e-3 rad/s (allowed: 1e-3 ≤ |ρ| ≤ 1000 rad/s)",
                    super::number(r.input_speed_radps)
                ),
            ));
        }
        v.range("rig.load_torque_n_m", r.load_torque_n_m, 0.0, 1e3, true)?;
        v.range("rig.ramp_s", r.ramp_s, 0.0, 1e3, true)?;
        // Up to 1e7 s (116 days), as a plan's duration.
        v.range_ends("rig.duration_s", r.duration_s, (0.0, false), (1e7, true))?;
        let (step, key) = match p.integrator {
            Integrator::Implicit => (p.implicit_dt_s, "implicit_dt_s"),
            Integrator::Exact => (p.dt_s, "dt_s"),
        };
        if r.duration_s < step {
            return Err(v.err(
                "rig.duration_s",
                format!(
                    "{} s is shorter than one time step dynamic.{key} = {} s (allowed [{}, 1e7] s)",
                    super::number(r.duration_s),
                    super::number(step),
                    super::number(step)
                ),
            ));
        }
        if r.input_speed_radps.abs() > speed {
            return Err(v.err(
                "rig.input_speed_radps",
                format!(
                    "|ρ| = {} rad/s exceeds the motor speed limit {speed} rad/s",
                    r.input_speed_radps.abs()
                ),
            ));
        }
        p.links.truncate(1);
        p.eta1.clear();
        p.eta2.clear();
        p.rig = Some(RigParams {
            alpha_rad: r.alpha_deg.to_radians(),
            input_speed_radps: r.input_speed_radps,
            load_torque_n_m: r.load_torque_n_m,
            ramp_s: r.ramp_s,
        });
    }
    // The model, compiled once: the plant takes it, and the material limit on the preload
    // (an error unless the scene allows overload) is its allowable normal force.
    let x0 = match (arm, p.rig) {
        (Some(a), _) => a.initial,
        (None, Some(r)) => Configuration::new(&[r.alpha_rad], 0.0),
        (None, None) => unreachable!("a scene is an arm or a rig"),
    };
    let model = GearModel::compile(&p, &x0).map_err(|e| v.err("dynamic", e.to_string()))?;
    let allowable = model.allowable_normal_force_n();
    let preload = model.preload_n;
    let (geo_wheel_radius, geo_wheel_width) = (
        model.params.gear.wheel_radius_m,
        model.params.gear.wheel_width_m,
    );
    let field = if d.spacer_mm.is_some() {
        "spacer_mm"
    } else {
        "preload_n"
    };
    // Springs weaker than the ball's weight (at standard gravity, whatever the scene's) do not
    // hold it on its wheels: a gear preloaded below it transmits nothing, its contacts open,
    // and "no gross slip" would pass it.
    let weight = model.masses.m_ball * 9.81;
    let wheel_weight = (model.masses.m_wheel + model.masses.m_tip) * 9.81;
    if preload < weight {
        return Err(v.err(
            &f(field),
            format!(
                "preload {} N is below the ball's weight {} N: the springs would not hold it on its wheels (allowed [{}, {}] N)",
                newtons(preload),
                newtons(weight),
                newtons(weight.max(wheel_weight)),
                newtons(allowable)
            ),
        ));
    }
    // The same for a support wheel, which its spring carries: under a preload below its
    // weight the spring sags and lets the ball go (a 5 m wheel on the default spring).
    if wheel_weight > allowable && !d.allow_overload {
        return Err(v.err(
            &f("wheel_radius_m"),
            format!(
                "{} m: a support wheel of this size weighs {} N, more than the allowable normal force {} N, so no preload both holds it on its spring and keeps the contacts within their strength: choose a smaller or narrower wheel",
                super::number(geo_wheel_radius),
                newtons(wheel_weight),
                newtons(allowable)
            ),
        ));
    }
    if preload < wheel_weight {
        return Err(v.err(
            &f(field),
            format!(
                "preload {} N is below a support wheel's weight {} N (wheel_radius_m = {} m, wheel_width_m = {} m): its spring would sag under it and let the ball go (allowed [{}, {}] N, or a lighter wheel)",
                newtons(preload),
                newtons(wheel_weight),
                super::number(geo_wheel_radius),
                super::number(geo_wheel_width),
                newtons(wheel_weight.max(weight)),
                newtons(allowable)
            ),
        ));
    }
    // A wheel too large for the ball meets its neighbours (after the weight rules: a wheel
    // both too heavy and too large is named for its weight, which no layout helps).
    let radius_limit = largest_wheel_radius_m(model.params.gear.ball_radius_m);
    if geo_wheel_radius > radius_limit {
        let (key, allowed) = if d.wheel_radius_m.is_some() || d.ball_radius_m.is_none() {
            (
                "wheel_radius_m",
                format!(
                    "[{}, {}] m",
                    super::number(r_lo),
                    significant(round_outward_to(radius_limit, 4, f64::floor), 4)
                ),
            )
        } else {
            (
                "ball_radius_m",
                format!(
                    "[{}, {}] m",
                    significant(
                        round_outward_to(smallest_ball_radius_m(geo_wheel_radius), 4, f64::ceil),
                        4
                    ),
                    super::number(r_hi)
                ),
            )
        };
        return Err(v.err(
            &f(key),
            format!(
                "wheel radius {} m on a {} m ball is outside the allowed range {allowed}: the input wheel at the pole and an output wheel on the equator, 90° apart, lie in one plane where the joint passes 0°, and their rims meet once the wheel radius passes (1 + √2) × the ball radius",
                super::number(geo_wheel_radius),
                super::number(model.params.gear.ball_radius_m)
            ),
        ));
    }
    if preload > allowable && !d.allow_overload {
        return Err(v.err(
            &f(field),
            format!(
                "preload {} N exceeds the allowable normal force {} N of {} on this geometry at safety factor {} (allowed [{}, {}] N; set allow_overload = true to run it anyway)",
                newtons(preload),
                newtons(allowable),
                material.name,
                p.safety_factor,
                newtons(weight.max(wheel_weight)),
                newtons(allowable)
            ),
        ));
    }
    // Hertz's theory holds for a patch small against the bodies' radii (as `nhsim contact`
    // holds its forces to): a soft material can spread the preload's patch past a tenth of the
    // smallest radius, where the contact, its stress and its traction describe nothing real.
    let geo = &model.params.gear;
    let r_min = BallOnWheel {
        ball_radius_m: geo.ball_radius_m,
        wheel_radius_m: geo.wheel_radius_m,
        rim: geo.rim,
    }
    .smallest_radius_m();
    let hertz_limit = small_patch_force_limit(&model.contact.hertz, r_min);
    if hertz_limit.is_nan() || preload > hertz_limit {
        let patch = model.contact.hertz.patch(preload);
        return Err(v.err(
            &f(field),
            format!(
                "at the preload {} N the contact patch's semi-axis {} m is more than a tenth of the smallest radius {} m with material `{}`: outside Hertz's small-patch range (preloads up to {} N keep within it)",
                newtons(preload),
                super::number(patch.a_x.max(patch.a_y)),
                super::number(r_min),
                material.name,
                newtons(hertz_limit)
            ),
        ));
    }
    Ok((model, trace))
}

/// A force for a message: one decimal from 0.1 N to 1e9 N, three significant digits below,
/// exponent form above.
fn newtons(x: f64) -> String {
    if !x.is_finite() || x.abs() >= 1e9 {
        super::number(x)
    } else if x.abs() >= 0.1 {
        format!("{x:.1}")
    } else {
        format!("{x:.3e}")
    }
}
