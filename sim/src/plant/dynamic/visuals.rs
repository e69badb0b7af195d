//! What the dynamic plant shows a viewer: its bodies in their physical hierarchy, each body's
//! name for messages, the contacts and the shafts (see [`crate::run::visual`]).

use super::chain::ChainPose;
use super::model::{GearModel, ShaftOutput, CONTACT_NAMES, IW, OW1, OW2, SW1, SW2};
use super::params::DynamicParams;
use super::state::State;
use crate::run::visual::{BodyPose, BodyVisual, ContactVisual, ShaftVisual, Shape};
use rapier3d_f64::math::Rotation;

/// A body of the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyId {
    /// Link l (0: the base).
    Link(usize),
    /// The ball of gear g (0-based).
    Ball(usize),
    /// Wheel k of gear g.
    Wheel(usize, usize),
    /// Spring tip k (0: SW₁'s, 1: SW₂'s) of gear g.
    Tip(usize, usize),
}

impl BodyId {
    /// A human name, for messages: `link 2`, `ball of gear 1`, `OW1 of gear 3`.
    pub fn name(self) -> String {
        match self {
            BodyId::Link(0) => "base".into(),
            BodyId::Link(i) => format!("link {i}"),
            BodyId::Ball(g) => format!("ball of gear {}", g + 1),
            BodyId::Wheel(g, k) => format!("{} of gear {}", CONTACT_NAMES[k], g + 1),
            BodyId::Tip(g, k) => format!("spring tip SW{} of gear {}", k + 1, g + 1),
        }
    }
}

/// The bodies a viewer draws for `gears` gears, in a fixed order: the base, the links, then per
/// gear the ball, IW, SW₁'s tip and SW₁ under link i−1, and OW₁, OW₂, SW₂'s tip and SW₂ under
/// link i.
pub(crate) fn body_list(p: &DynamicParams, gears: usize) -> Vec<(BodyId, BodyVisual)> {
    let mut v: Vec<(BodyId, BodyVisual)> = Vec::new();
    let mut link_paths = vec!["base".to_string()];
    v.push((
        BodyId::Link(0),
        BodyVisual {
            path: "base".into(),
            parent: None,
            shape: Shape::Box {
                center: [0.0, 0.0, -0.04],
                half_size: [0.05, 0.05, 0.005],
            },
        },
    ));
    let mut link_index = vec![0usize];
    for i in 1..=gears {
        let path = format!("{}/link{i}", link_paths[i - 1]);
        let l = p.links[i - 1].length_m;
        v.push((
            BodyId::Link(i),
            BodyVisual {
                path: path.clone(),
                parent: Some(link_index[i - 1]),
                shape: Shape::Box {
                    center: [0.5 * l, 0.0, -0.035],
                    half_size: [0.5 * l, 0.01, 0.003],
                },
            },
        ));
        link_index.push(v.len() - 1);
        link_paths.push(path);
    }
    let (r, w) = (p.gear.wheel_radius_m, p.gear.wheel_width_m);
    let wheel = |k: usize| Shape::Cylinder {
        radius: r,
        length: w,
        axis: super::model::axis_local(k).to_array(),
    };
    let tip = Shape::Box {
        center: [0.0; 3],
        half_size: [0.004, 0.004, 0.004],
    };
    for gi in 0..gears {
        let (pi, ni) = (link_index[gi], link_index[gi + 1]);
        let (pp, np) = (&link_paths[gi], &link_paths[gi + 1]);
        let j = gi + 1;
        let mut push = |id, path: String, parent, shape| {
            v.push((
                id,
                BodyVisual {
                    path,
                    parent: Some(parent),
                    shape,
                },
            ));
            v.len() - 1
        };
        push(
            BodyId::Ball(gi),
            format!("{pp}/gear{j}/ball"),
            pi,
            Shape::Sphere {
                radius: p.gear.ball_radius_m,
            },
        );
        push(
            BodyId::Wheel(gi, IW),
            format!("{pp}/gear{j}/IW"),
            pi,
            wheel(IW),
        );
        let t1 = push(
            BodyId::Tip(gi, 0),
            format!("{pp}/gear{j}/SW1_spring"),
            pi,
            tip,
        );
        push(
            BodyId::Wheel(gi, SW1),
            format!("{pp}/gear{j}/SW1_spring/SW1"),
            t1,
            wheel(SW1),
        );
        push(
            BodyId::Wheel(gi, OW1),
            format!("{np}/gear{j}/OW1"),
            ni,
            wheel(OW1),
        );
        push(
            BodyId::Wheel(gi, OW2),
            format!("{np}/gear{j}/OW2"),
            ni,
            wheel(OW2),
        );
        let t2 = push(
            BodyId::Tip(gi, 1),
            format!("{np}/gear{j}/SW2_spring"),
            ni,
            tip,
        );
        push(
            BodyId::Wheel(gi, SW2),
            format!("{np}/gear{j}/SW2_spring/SW2"),
            t2,
            wheel(SW2),
        );
    }
    v
}

/// The five contacts of each of `gears` gears, named `gear<j>/<contact>`, unloaded.
pub(crate) fn contact_list(gears: usize) -> Vec<ContactVisual> {
    (0..gears)
        .flat_map(|g| CONTACT_NAMES.map(move |c| format!("gear{}/{c}", g + 1)))
        .map(|name| ContactVisual {
            name,
            ..Default::default()
        })
        .collect()
}

/// World poses of `model.bodies` from the reduced state (links from the chain's `pose`).
pub(crate) fn reduced_poses(
    model: &GearModel,
    state: &State,
    pose: &ChainPose,
    out: &mut Vec<BodyPose>,
) {
    out.clear();
    for (b, _) in &model.bodies {
        let (pos, rot) = match *b {
            BodyId::Link(i) => {
                let f = pose.frame(i);
                (f.o, f.rot())
            }
            BodyId::Ball(g) => (state.gears[g].ball.pos, state.gears[g].ball.rot),
            BodyId::Wheel(g, k) => {
                let w = &model.gears[g].wheels[k];
                let (c, _, _) = model.wheel_in_world(g, k, &state.gears[g], pose);
                let angle = state.gears[g].wheels[k].angle;
                (
                    c,
                    pose.frame(w.link).rot() * Rotation::from_axis_angle(w.axis_local, angle),
                )
            }
            BodyId::Tip(g, k) => {
                let sp = &model.gears[g].springs[k];
                let f = pose.frame(sp.link);
                (
                    f.o + f.rot() * (sp.rest_local + sp.dir_local * state.gears[g].tips[k].s),
                    f.rot(),
                )
            }
        };
        out.push(BodyPose {
            translation: pos.to_array(),
            rotation_xyzw: [rot.x, rot.y, rot.z, rot.w],
        });
    }
}

/// Each shaft from its driving wheel to what it drives, at the bodies' `poses` (in
/// `model.bodies` order). Names are set once; afterwards only the end points change.
pub(crate) fn shafts(model: &GearModel, poses: &[BodyPose], out: &mut Vec<ShaftVisual>) {
    if out.len() != model.shafts.len() {
        *out = model
            .shafts
            .iter()
            .map(|sh| ShaftVisual {
                name: sh.name.clone(),
                ..Default::default()
            })
            .collect();
    }
    let at = |id: BodyId| {
        model
            .bodies
            .iter()
            .position(|(b, _)| *b == id)
            .map_or([0.0; 3], |i| poses[i].translation)
    };
    for (sh, v) in model.shafts.iter().zip(out.iter_mut()) {
        v.from = at(BodyId::Wheel(sh.input_gear, sh.input_wheel));
        v.to = match sh.output {
            ShaftOutput::Joint { index } => at(BodyId::Link(index + 1)),
            ShaftOutput::InputWheel { gear } => at(BodyId::Wheel(gear, IW)),
        };
    }
}
