//! The controller as the real mechanism's electronics run it: the encoders read once per control
//! period, through their resolution and seeded noise, and that one reading is what the controller
//! gets until the next — for its discrete part and its command alike (zero-order hold); the
//! commands are clamped to the motors' speed limits.

use super::laws::VelocityServo;
use super::params::EncoderParams;
use crate::config::{Command, Configuration};
use crate::control::Controller;
use crate::SimError;

/// One control instant's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The clamped speed targets (u₁, u₂) for the motors [rad/s].
    pub targets: (f64, f64),
    /// Whether each command exceeded its motor's speed limit.
    pub clamped: [bool; 2],
}

/// The sampler's state: the next control instant, the held reading and command, and the noise
/// generator.
#[derive(Debug, Clone)]
pub struct Sampler {
    period_s: f64,
    encoders: EncoderParams,
    next_control: f64,
    /// The reading of the latest control instant, and that instant [s].
    reading: Option<(f64, Configuration)>,
    /// The last command, as the controller gave it.
    pub command: Command,
    rng: u64,
}

impl Sampler {
    /// A sampler at `period_s` [s] reading through `encoders` (its seed starts the noise).
    pub fn new(period_s: f64, encoders: EncoderParams) -> Self {
        Self {
            period_s,
            encoders,
            next_control: 0.0,
            reading: None,
            command: Command::default(),
            rng: encoders.seed ^ 0x9E37_79B9_7F4A_7C15,
        }
    }

    fn next_noise(&mut self) -> f64 {
        // xorshift64* → two uniforms → Box–Muller (deterministic for a seed).
        let mut u = || {
            self.rng ^= self.rng >> 12;
            self.rng ^= self.rng << 25;
            self.rng ^= self.rng >> 27;
            ((self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5)
                / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }

    /// One encoder's reading of the angle `v` [rad]: plus noise, then quantised.
    fn read(&mut self, v: f64) -> f64 {
        let e = self.encoders;
        let mut y = v;
        if e.noise_rad > 0.0 {
            y += e.noise_rad * self.next_noise();
        }
        if e.resolution_rad > 0.0 {
            y = (y / e.resolution_rad).round() * e.resolution_rad;
        }
        y
    }

    /// Whether t is a control instant (at or past the next one).
    fn due(&self, t: f64) -> bool {
        t >= self.next_control - 1e-12
    }

    /// What the encoders read at time t of the true configuration `x`: at a control instant a
    /// new reading (taken once per instant, however often it is asked for), in between the
    /// reading of the latest instant.
    pub fn measure(&mut self, t: f64, mut x: Configuration) -> Configuration {
        if !self.due(t) {
            return self.reading.map_or(x, |(_, y)| y);
        }
        if let Some((at, y)) = self.reading {
            if at == self.next_control {
                return y;
            }
        }
        for i in 0..x.joints() {
            let v = self.read(x.theta()[i]);
            x.theta_mut()[i] = v;
        }
        x.phi = self.read(x.phi);
        self.reading = Some((self.next_control, x));
        x
    }

    /// At a control instant, asks the controller for a command on the encoders' reading of the
    /// true configuration `x` ([`Self::measure`]) and clamps it to the motors' speed limits.
    /// `None` between control instants (the command is held).
    pub fn sample(
        &mut self,
        t: f64,
        x: Configuration,
        ctrl: &dyn Controller,
        motors: [&VelocityServo; 2],
    ) -> Result<Option<Sample>, SimError> {
        if !self.due(t) {
            return Ok(None);
        }
        let y = self.measure(t, x);
        self.command = ctrl
            .command(t, &y)
            .map_err(|source| SimError::Control { t, source })?;
        self.next_control += self.period_s;
        let (u1, c1) = motors[0].command(self.command.u1);
        let (u2, c2) = motors[1].command(self.command.u2);
        Ok(Some(Sample {
            targets: (u1, u2),
            clamped: [c1, c2],
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControlError;

    /// Commands the encoder reading it was given, as (θ₁, φ).
    struct Echo;
    impl Controller for Echo {
        fn name(&self) -> &'static str {
            "echo"
        }
        fn sample(&mut self, _: f64, _: &Configuration) -> Result<(), ControlError> {
            Ok(())
        }
        fn command(&self, _: f64, y: &Configuration) -> Result<Command, ControlError> {
            Ok(Command {
                u1: y.theta()[0],
                u2: y.phi,
            })
        }
    }

    const SERVO: VelocityServo = VelocityServo {
        gain_n_m_s_per_rad: 50.0,
        torque_limit_n_m: 2.0,
        speed_limit_radps: 10.0,
    };

    #[test]
    fn samples_once_per_period_and_holds_in_between() {
        let mut s = Sampler::new(1e-3, EncoderParams::default());
        let x = Configuration::new(&[0.3, 0.1], 2.0);
        let mut instants = 0;
        for k in 0..20 {
            let t = k as f64 * 2.5e-4;
            if let Some(out) = s.sample(t, x, &Echo, [&SERVO, &SERVO]).unwrap() {
                instants += 1;
                assert_eq!(out.targets, (0.3, 2.0));
            }
        }
        assert_eq!(instants, 5, "20 steps of 0.25 ms are 5 control periods");
    }

    /// One reading per control instant: the controller's discrete part (through `measure`) and
    /// its command get the same noisy value, and between instants the reading is held.
    #[test]
    fn the_controller_gets_one_reading_per_control_instant() {
        let enc = EncoderParams {
            noise_rad: 1e-3,
            seed: 3,
            ..Default::default()
        };
        let mut s = Sampler::new(1e-3, enc);
        let x = Configuration::new(&[0.2, 0.0], 1.0);
        let seen = s.measure(0.0, x);
        assert_ne!(seen, x, "noise reaches the reading");
        assert_eq!(
            s.measure(0.0, x),
            seen,
            "asked twice at one instant: one reading"
        );
        s.sample(0.0, x, &Echo, [&SERVO, &SERVO]).unwrap().unwrap();
        assert_eq!(
            s.command.u1,
            seen.theta()[0],
            "the command saw the same reading"
        );
        let moved = Configuration::new(&[0.5, 0.0], 2.0);
        assert_eq!(s.measure(5e-4, moved), seen, "held between instants");
        assert_ne!(
            s.measure(1e-3, moved),
            seen,
            "a new reading at the next instant"
        );
    }

    #[test]
    fn readings_are_quantised_and_commands_clamped_to_the_speed_limit() {
        let enc = EncoderParams {
            resolution_rad: 0.01,
            ..Default::default()
        };
        let mut s = Sampler::new(1e-3, enc);
        let x = Configuration::new(&[0.123_456, 0.0], 12.345);
        let out = s.sample(0.0, x, &Echo, [&SERVO, &SERVO]).unwrap().unwrap();
        assert!((out.targets.0 - 0.12).abs() < 1e-12);
        assert_eq!(out.targets.1, 10.0);
        assert_eq!(out.clamped, [false, true]);
        assert!(
            (s.command.u2 - 12.35).abs() < 1e-12,
            "the controller saw 12.35"
        );
    }

    /// Seeded noise: the same seed gives the same readings, another seed others, and their
    /// spread is the configured standard deviation (2 % over 4000 readings).
    #[test]
    fn noise_is_seeded_and_has_the_configured_spread() {
        let readings = |seed: u64| {
            let enc = EncoderParams {
                noise_rad: 1e-3,
                seed,
                ..Default::default()
            };
            let mut s = Sampler::new(1e-3, enc);
            let x = Configuration::new(&[0.0, 0.0], 0.0);
            (0..4000)
                .map(|k| {
                    s.sample(k as f64 * 1e-3, x, &Echo, [&SERVO, &SERVO])
                        .unwrap()
                        .unwrap()
                        .targets
                        .0
                })
                .collect::<Vec<f64>>()
        };
        let (a, b, c) = (readings(7), readings(7), readings(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
        let sd = (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
        assert!((sd / 1e-3 - 1.0).abs() < 0.02, "σ = {sd}");
    }
}
