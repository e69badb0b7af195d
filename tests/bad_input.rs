//! The bad-input catalogue: every case goes through the CLI and must give exit code 2,
//! no panic, and a message that names the file and, for a field, its line and the field.

use assert_cmd::Command;

const RIG: &str = include_str!("../scenes/builtin/gear/rig.toml");
const SIM1: &str = include_str!("../scenes/builtin/paper/sim1.toml");

/// One catalogue entry: the scene bytes, and what the message must name (line, field), if a
/// field is at fault.
struct Case {
    what: &'static str,
    bytes: Vec<u8>,
    at: Option<(usize, &'static str)>,
    needle: &'static str,
}

fn line_of(src: &str, pat: &str) -> usize {
    src.lines()
        .position(|l| l.contains(pat))
        .unwrap_or_else(|| panic!("`{pat}` not in scene"))
        + 1
}

fn edit(src: &str, from: &str, to: &str) -> String {
    assert!(src.contains(from), "`{from}` not in scene");
    src.replacen(from, to, 1)
}

fn catalogue() -> Vec<Case> {
    let rig_with = |extra: &str| {
        edit(
            RIG,
            "preload_n = 50.0",
            &format!("preload_n = 50.0\n{extra}"),
        )
    };
    let mut v = vec![
        Case {
            what: "empty file",
            bytes: vec![],
            at: None,
            needle: "description",
        },
        Case {
            what: "binary garbage",
            bytes: (0..4096u32)
                .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
                .collect(),
            at: None,
            needle: "UTF-8",
        },
        Case {
            what: "10 MB file",
            bytes: {
                let mut b = RIG.as_bytes().to_vec();
                b.extend(std::iter::repeat_n(b'#', 10 << 20));
                b
            },
            at: None,
            needle: "larger than",
        },
        Case {
            what: "unknown key",
            bytes: rig_with("preload_newtons = 3.0").into_bytes(),
            at: Some((
                line_of(&rig_with("preload_newtons = 3.0"), "preload_newtons"),
                "dynamic.preload_newtons",
            )),
            needle: "unknown field",
        },
        Case {
            what: "wrong type",
            bytes: edit(RIG, "alpha_deg = 30.0", "alpha_deg = \"thirty\"").into_bytes(),
            at: Some((line_of(RIG, "alpha_deg"), "rig.alpha_deg")),
            needle: "invalid type",
        },
        Case {
            what: "NaN",
            bytes: edit(RIG, "alpha_deg = 30.0", "alpha_deg = nan").into_bytes(),
            at: Some((line_of(RIG, "alpha_deg"), "rig.alpha_deg")),
            needle: "allowed",
        },
        Case {
            what: "infinity",
            bytes: edit(RIG, "preload_n = 50.0", "preload_n = inf").into_bytes(),
            at: Some((line_of(RIG, "preload_n"), "dynamic.preload_n")),
            needle: "allowed",
        },
        Case {
            what: "preload above the allowable normal force",
            bytes: edit(RIG, "preload_n = 50.0", "preload_n = 250.0").into_bytes(),
            at: Some((line_of(RIG, "preload_n"), "dynamic.preload_n")),
            needle: "allow_overload",
        },
        Case {
            what: "|θ0| ≥ 90° for a chained-form controller",
            bytes: edit(SIM1, "theta0_deg = [-20.0,", "theta0_deg = [95.0,").into_bytes(),
            at: Some((line_of(SIM1, "theta0_deg"), "manipulator.theta0_deg")),
            needle: "90",
        },
        Case {
            what: "duplicated key",
            bytes: rig_with("preload_n = 60.0").into_bytes(),
            at: Some((
                line_of(&rig_with("preload_n = 60.0"), "preload_n = 60.0"),
                "dynamic.preload_n",
            )),
            needle: "duplicate key",
        },
        Case {
            what: "duplicated table",
            bytes: format!("{RIG}\n[rig]\nalpha_deg = 1.0\n").into_bytes(),
            at: None,
            needle: "rig",
        },
        // A [simulation] table with a plant only: the message names the plant, not a
        // duration the scene does not hold.
        Case {
            what: "a rig on the kinematic plant",
            bytes: format!("{RIG}\n[simulation]\nplant = \"kinematic\"\n").into_bytes(),
            at: Some((RIG.lines().count() + 3, "simulation.plant")),
            needle: "dynamic plant only",
        },
    ];
    // Zero and negative radii, masses and stiffnesses: each names its field and (0, ∞).
    let ranges = [
        ("ball_radius_m", "0.0"),
        ("ball_radius_m", "-0.019"),
        ("wheel_radius_m", "-0.01"),
        ("crown_radius_m", "0.0"),
        // Above the wheel's radius the crowned rim would lose its contact point.
        ("crown_radius_m", "0.02"),
        // Kalker's coefficients: positive, finite, below 100.
        ("creep_c11", "0.0"),
        ("creep_c22", "-3.7"),
        ("creep_c23", "inf"),
        ("creep_c33", "1e9"),
        ("link_mass_kg", "0.0"),
        ("link_mass_kg", "-0.3"),
        ("spring_stiffness_n_per_m", "0.0"),
        ("spring_stiffness_n_per_m", "-1e5"),
        ("shaft_stiffness_n_m_per_rad", "-20.0"),
        ("mu", "-0.1"),
        ("dt_s", "0.0"),
        // The implicit step may not exceed the control period (1e-3 s).
        ("implicit_dt_s", "0.01"),
        ("newton_tolerance", "0.0"),
        ("joint_rate_jump_radps", "0.0"),
        ("joint_rate_jump_radps", "nan"),
        ("exact_pgs_iterations", "0"),
        ("exact_pgs_iterations", "2.5"),
        // Found by an adversarial pass over the CLI: each of these ran and printed nonsense.
        ("mu", "1e300"),
        ("wheel_width_m", "1e-9"),
        ("ball_radius_m", "1e-9"),
        ("dt_s", "1e-300"),
        // Each of these ran to exit 0 with nonsense (a ratio error of −954 %, an allowable
        // force of inf N, θ₁ = −225°) or blamed another key.
        ("backlash_deg", "1e9"),
        ("backlash_deg", "-1.0"),
        ("spring_stiffness_n_per_m", "1e300"),
        ("creep_c11", "1e-300"),
        ("motor_torque_limit_n_m", "1e-300"),
        ("safety_factor", "1e-300"),
        ("encoder_resolution_rad", "10.0"),
        ("encoder_noise_rad", "10.0"),
        ("control_period_s", "1e-300"),
        ("link_mass_kg", "1e300"),
        ("shaft_stiffness_n_m_per_rad", "1e300"),
        ("shaft_damping_n_m_s_per_rad", "1e300"),
        ("trace_interval_s", "1e300"),
        // Wheels that run into each other around the ball: a wheel past (1 + √2) × the ball's
        // radius meets its neighbour 90° away where the joint passes 0° (a 0.1 m wheel ran,
        // reported as gross slip); a ball too small for its wheels, likewise; a width of
        // twice the ball's radius puts the output wheels into each other.
        ("wheel_radius_m", "0.05"),
        ("ball_radius_m", "0.004"),
        ("wheel_width_m", "0.04"),
    ];
    // (lines before the key, key, value, needle). The brush's grid: whole numbers from 2, and
    // only with the brush.
    let ranges = ranges.into_iter().map(|(k, b)| ("", k, b, "allowed"));
    for (law, key, bad, needle) in ranges.chain([
        ("traction_law = \"brush\"\n", "brush_strips", "1", "allowed"),
        (
            "traction_law = \"brush\"\n",
            "brush_strips",
            "200",
            "allowed",
        ),
        (
            "traction_law = \"brush\"\n",
            "brush_elements",
            "12.5",
            "allowed",
        ),
        ("", "brush_elements", "16", "traction_law = \"brush\""),
    ]) {
        let src = rig_with(&format!("{law}{key} = {bad}"));
        let line = line_of(&src, &format!("{key} = {bad}"));
        let field: &'static str = Box::leak(format!("dynamic.{key}").into_boxed_str());
        v.push(Case {
            what: field,
            bytes: src.into_bytes(),
            at: Some((line, field)),
            needle,
        });
    }
    // The rig's own keys, and keys a rig would ignore: (edit, the line at fault, field, needle).
    for (from, to, at, field, needle) in [
        (
            "alpha_deg = 30.0",
            "alpha_deg = 90.0",
            "alpha_deg",
            "rig.alpha_deg",
            "allowed",
        ),
        (
            "input_speed_radps = 10.0",
            "input_speed_radps = 0.0",
            "input_speed_radps",
            "rig.input_speed_radps",
            "at least 1e-3",
        ),
        (
            "preload_n = 50.0",
            "preload_n = 1e-12",
            "preload_n",
            "dynamic.preload_n",
            "ball's weight",
        ),
        (
            "[dynamic]",
            "[simulation]\nduration_s = 0.001\n\n[dynamic]",
            "duration_s = 0.001",
            "simulation.duration_s",
            "rig.duration_s",
        ),
        // Within a degree of 90° the ideal ratio divides by less than 0.0175; a speed of
        // 1e-300 rad/s and a run of 1e300 s passed.
        (
            "alpha_deg = 30.0",
            "alpha_deg = 89.9999",
            "alpha_deg",
            "rig.alpha_deg",
            "allowed",
        ),
        (
            "input_speed_radps = 10.0",
            "input_speed_radps = 1e-300",
            "input_speed_radps",
            "rig.input_speed_radps",
            "allowed",
        ),
        (
            "duration_s = 0.2",
            "duration_s = 1e300",
            "duration_s",
            "rig.duration_s",
            "allowed",
        ),
    ] {
        let src = edit(RIG, from, to);
        let line = line_of(&src, at);
        v.push(Case {
            what: field,
            bytes: src.into_bytes(),
            at: Some((line, field)),
            needle,
        });
    }
    // The laws' gains: a gear constant of 1e300 (θ₁ = NaN), Sørdalen's saturation and period
    // at 1e-300 (θ₁ = −inf), an LQR weight of 1e300.
    let sim3 = include_str!("../scenes/builtin/paper/sim3.toml");
    let sim4 = include_str!("../scenes/builtin/paper/sim4.toml");
    for (src, from, to, field) in [
        (SIM1, "k = [0.1,", "k = [1e300,", "manipulator.k[0]"),
        (
            sim3,
            "gamma_max = 10.0",
            "gamma_max = 1e-300",
            "controller.sordalen.gamma_max",
        ),
        (
            sim3,
            "period_s = 6.283185307179586",
            "period_s = 1e-300",
            "controller.sordalen.period_s",
        ),
        (
            sim4,
            "r = 0.1",
            "r = 1e300",
            "controller.pseudolinear.lqr.r",
        ),
    ] {
        let src = edit(src, from, to);
        v.push(Case {
            what: field,
            at: Some((line_of(&src, to), field)),
            bytes: src.into_bytes(),
            needle: "allowed",
        });
    }
    // Whole-scene edits: (what, scene, the text on the line at fault, field, needle).
    let singles: Vec<(&'static str, String, &'static str, &'static str, &'static str)> = vec![
        // So soft a material that the preload's patch is not small against the radii (a = 7.6
        // mm on a 10 mm wheel at E = 1 MPa): Hertz's theory describes no such contact.
        (
            "a preload's patch outside Hertz's small-patch range",
            format!(
                "{}\n[material]\nname = \"rubbery\"\nyoungs_modulus_pa = 1e6\npoisson_ratio = 0.3\ndensity_kg_m3 = 7830.0\nshear_strength_pa = 7e8\n",
                edit(RIG, "preload_n = 50.0", "preload_n = 50.0\nallow_overload = true")
            ),
            "preload_n",
            "dynamic.preload_n",
            "small-patch",
        ),
        (
            "a blank material name",
            format!(
                "{RIG}\n[material]\nname = \" \"\nyoungs_modulus_pa = 2.08e11\npoisson_ratio = 0.3\ndensity_kg_m3 = 7830.0\nshear_strength_pa = 7e8\n"
            ),
            "name = \" \"",
            "material.name",
            "visible character",
        ),
        // A polynomial plan over almost no travel of φ presses joint 2 against the chart's
        // edge (89.99999999°): its inputs are astronomically large (the run stopped in its
        // first step).
        (
            "a polynomial path at the chained form's singularity",
            edit(SIM1, "phi_rad = 20.0", "phi_rad = 1e-9"),
            "phi_rad = 1e-9",
            "target.phi_rad",
            "singularity",
        ),
        // An [expect] path whose first part is a metric and whose tail is a typo.
        (
            "an [expect] path with a typo past its first part",
            format!("{RIG}\"dynamic.rig.ratio_eror\" = {{ value = 0.0, tol = 1e-3 }}\n"),
            "ratio_eror",
            "expect.dynamic.rig.ratio_eror",
            "ratio_error",
        ),
        // [expect] paths no summary of this scene can hold: a sixth contact, a fourth joint,
        // the dynamic report of a kinematic run, a plan's report without a plan.
        (
            "an [expect] on a contact a gear does not have",
            format!("{RIG}\"dynamic.gears[0].contacts[9].slip_fraction\" = {{ max = 1.0 }}\n"),
            "contacts[9]",
            "expect.dynamic.gears[0].contacts[9].slip_fraction",
            "indices allowed [0, 4]",
        ),
        (
            "an [expect] on a joint the arm does not have",
            format!("{SIM1}\"final_theta_deg[7]\" = {{ max = 1.0 }}\n"),
            "final_theta_deg[7]",
            "expect.final_theta_deg[7]",
            "3 joints",
        ),
        (
            "an [expect] on the dynamic report of a kinematic run",
            format!("{SIM1}\"dynamic.max_normal_force_n\" = {{ max = 1.0 }}\n"),
            "dynamic.max_normal_force_n",
            "expect.dynamic.max_normal_force_n",
            "kinematic plant",
        ),
        (
            "an [expect] on a plan the scene does not make",
            format!("{SIM1}\"planned.duration_s\" = {{ max = 1.0 }}\n"),
            "planned.duration_s",
            "expect.planned.duration_s",
            "limits",
        ),
        // Without friction the gear passes nothing: the law's ratios to its budget μN lose
        // their meaning (the rig's ratio read −959 %).
        (
            "a friction coefficient of 0 on the dynamic plant",
            rig_with("mu = 0.0"),
            "mu = 0.0",
            "dynamic.mu",
            "[0.01, 2]",
        ),
        // A gross-slip creepage above 1 hides gross slip (1e308 reported none while the
        // overloaded rig's ratio collapsed).
        (
            "a gross-slip creepage above 1",
            rig_with("gross_slip_creepage = 1e308"),
            "gross_slip_creepage",
            "dynamic.gross_slip_creepage",
            "[1e-6, 1]",
        ),
        (
            "a rig run shorter than one step",
            edit(RIG, "duration_s = 0.2", "duration_s = 1e-300"),
            "duration_s = 1e-300",
            "rig.duration_s",
            "shorter than one time step",
        ),
        (
            "two law tables",
            edit(
                SIM1,
                "[controller.polynomial]",
                "[controller.pseudolinear]\na0_radps = -0.3\ngains = [1.0, 1.0, 1.0]\n\n[controller.polynomial]",
            ),
            "[controller.pseudolinear]",
            "controller",
            "exactly one law table",
        ),
        // A polynomial plan from within 0.1° of the singularity: its inputs are unbounded at
        // the start, whatever φ does (the message blamed φ's travel).
        (
            "a polynomial plan from the chained form's singularity",
            edit(SIM1, "theta0_deg = [-20.0,", "theta0_deg = [-89.99,"),
            "theta0_deg",
            "manipulator.theta0_deg[0]",
            "within 0.1°",
        ),
        // A kinematic step of 1e-300 s passed and the run was refused for the size of its
        // trace, with a 300-digit figure blamed on the plan's duration.
        (
            "a kinematic step under 1e-7 s",
            edit(SIM1, "dt_s = 1e-3", "dt_s = 1e-300"),
            "dt_s = 1e-300",
            "simulation.dt_s",
            "[1e-7, 0.1)",
        ),
        // A wheel heavier than the preload: its spring sags under it (a 5 m wheel failed as
        // an energy error after its first steps, blamed on the time step).
        (
            "a support wheel heavier than the preload",
            rig_with("wheel_radius_m = 0.3"),
            "preload_n = 50.0",
            "dynamic.preload_n",
            "support wheel's weight",
        ),
        (
            "a support wheel heavier than any allowable preload",
            rig_with("wheel_radius_m = 5.0"),
            "wheel_radius_m = 5.0",
            "dynamic.wheel_radius_m",
            "no preload",
        ),
        (
            "an integer past 64 bits",
            rig_with("slip_substeps = 99999999999999999999"),
            "slip_substeps",
            "dynamic.slip_substeps",
            "outside every field's range",
        ),
        // A check that cannot fail: a rig's error index is 0 whatever its gear does.
        (
            "an [expect] on a rig's error index",
            format!("{RIG}\"error_index_deg\" = {{ value = 0.0, tol = 1e-3 }}\n"),
            "\"error_index_deg\"",
            "expect.error_index_deg",
            "not measured",
        ),
    ];
    for (what, src, pat, field, needle) in singles {
        v.push(Case {
            what,
            at: Some((line_of(&src, pat), field)),
            bytes: src.into_bytes(),
            needle,
        });
    }
    let src = edit(SIM1, "duration_s = 10.0", "duration_s = 1e-6");
    v.push(Case {
        what: "a plan shorter than one step",
        at: Some((
            line_of(&src, "duration_s = 1e-6"),
            "controller.polynomial.duration_s",
        )),
        bytes: src.into_bytes(),
        needle: "shorter than one time step",
    });
    v
}

#[test]
fn every_bad_input_is_exit_2_with_file_line_and_field_and_no_panic() {
    let dir = tempfile::tempdir().unwrap();
    for (i, c) in catalogue().iter().enumerate() {
        let f = dir.path().join(format!("case{i}.toml"));
        std::fs::write(&f, &c.bytes).unwrap();
        let out = Command::cargo_bin("nhsim")
            .unwrap()
            .args(["run", f.to_str().unwrap(), "--out"])
            .arg(dir.path().join(format!("out{i}")))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {err}", c.what);
        assert!(!err.contains("panicked"), "{}: {err}", c.what);
        assert!(
            err.contains(&format!("case{i}.toml")),
            "{}: no file in {err}",
            c.what
        );
        assert!(
            err.contains(c.needle),
            "{}: `{}` not in {err}",
            c.what,
            c.needle
        );
        if let Some((line, field)) = c.at {
            assert!(
                err.contains(&format!(":{line}:")),
                "{}: no line {line} in {err}",
                c.what
            );
            if !field.is_empty() {
                assert!(err.contains(field), "{}: no `{field}` in {err}", c.what);
            }
        }
        assert!(
            !dir.path().join(format!("out{i}/summary.json")).exists(),
            "{}: a summary was written",
            c.what
        );
    }
}
