//! `wave_flap` (the flap variant of CASES.md §D `wave_maker`): the flap wave maker of
//! `cases/wave_flap.ron` — a flap hinged at the floor, its own prescribed solid next to a
//! fixed tank, making regular waves of a target height H and period T in depth h, damping
//! zone at the far end.
//!
//! Reference and measurement as [`super::wave_maker`] (shared code there): the flap's stroke
//! at the still-water level read from its placement, times the transfer function of the
//! Havelock integral with f = (h + z)/h (a flap hinged at the floor), against the case's
//! target height (gate 10⁻⁶); the mean crest-to-trough height at each gauge against the
//! target height (gate 5 %, CASES.md's); no particle inside a solid.
//!
//! Geometry at the hinge (see the case file): two solids meeting at a corner do not see each
//! other — each mirrors its ghosts through its own faces and counts only its own ghosts in the
//! presence factor χ of the ghost pressure — so the fluid in the corner sees too little
//! pressure there and is drawn into it. The least bad layout found: the flap plate (0.4 m,
//! two supports thick) runs on 0.4 m below the floor into the tank's floor (free-slip both),
//! with `numerics.wall_contact` on; measured at h/Δx = 10 with both solids at rest, the
//! pressure next to the hinge is 7.5 % (flap) and 16 % (floor) below hydrostatic (a single
//! tank: < 0.5 %) and the largest spurious speed 0.087 m/s (a single tank: 0.024 m/s), with no
//! particle inside a solid.
//!
//! Both tiers run the case's 10.8 s in a 10 m flume: the quick tier at h/Δx = 10, the full tier at
//! h/Δx ∈ {20, 40}.

use super::wave_maker::WaveCase;

/// The flap wave-maker case.
pub const WAVE_FLAP: WaveCase = WaveCase {
    id: "wave_flap",
    title: "Flap wave maker hinged at the floor (h = 0.4 m, H = 0.0496 m, T = 1.2 s), its own \
            solid next to a fixed tank, with a damping zone: wave height at three gauges \
            against the target height of linear wave-maker theory (< 5 %).",
};
