//! Gait statistics of an episode: how the feet share the support, which other links touch the
//! terrain, and how high the base rides, counted over control steps.
//!
//! They make issue 16's "plausible gait" checkable from `eval`'s files instead of only from the
//! recordings: a trot supports the body on diagonal pairs (FL + RR, FR + RL), so among the steps
//! with exactly two feet down the diagonal share is near 1 for a trot, near 0 for a pace or a
//! bound, and about 1/3 for feet put down at random (the lateral share is a pace's); a crawl
//! rides low (small base clearance); knee strikes show as calf contacts, scraping as hip or thigh contacts. Definitions also in
//! `docs/evaluation.md`.

use serde::Serialize;

/// Feet in the simulator's order: FL, FR, RL, RR. The diagonal pairs are (FL, RR) and (FR, RL)
/// (a trot's), the lateral ones (FL, RL) and (FR, RR) (a pace's); the rest, (FL, FR) and
/// (RL, RR), are a bound's.
pub const DIAGONALS: [[usize; 2]; 2] = [[0, 3], [1, 2]];
const LATERALS: [[usize; 2]; 2] = [[0, 2], [1, 3]];

/// Which pair of feet carries the body on a step with exactly two feet down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// FL + RR or FR + RL (a trot's).
    Diagonal,
    /// FL + RL or FR + RR (a pace's).
    Lateral,
    /// FL + FR or RL + RR (a bound's).
    FrontRear,
}

/// The two-foot support of a contact pattern (FL, FR, RL, RR), or `None` unless exactly two
/// feet are down.
pub fn two_foot_support(feet: &[bool; 4]) -> Option<Support> {
    if feet.iter().filter(|&&d| d).count() != 2 {
        return None;
    }
    let any = |pairs: &[[usize; 2]; 2]| pairs.iter().any(|[a, b]| feet[*a] && feet[*b]);
    Some(if any(&DIAGONALS) {
        Support::Diagonal
    } else if any(&LATERALS) {
        Support::Lateral
    } else {
        Support::FrontRear
    })
}

/// What one control step contributes.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaitSample {
    /// Foot contact with the terrain, FL, FR, RL, RR.
    pub feet: [bool; 4],
    /// Calves touching the terrain (walls included).
    pub calves: u32,
    /// Hips and thighs touching the terrain (walls included).
    pub upper_legs: u32,
    /// Base height above the terrain's top surface under the base, m.
    pub clearance_m: f32,
}

/// Step counts of one episode (or, summed, of many), so that aggregates are exact step-weighted
/// shares.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct GaitStats {
    /// Control steps counted.
    pub steps: u32,
    /// Steps on which each foot (FL, FR, RL, RR) touched the terrain.
    pub foot_contact_steps: [u32; 4],
    /// Steps with exactly two feet down.
    pub two_foot_steps: u32,
    /// Of those, steps on which the two were a diagonal pair.
    pub diagonal_steps: u32,
    /// Of those, steps on which the two were a lateral pair (same side).
    pub lateral_steps: u32,
    /// Steps with at least one calf on the terrain.
    pub calf_contact_steps: u32,
    /// Steps with at least one hip or thigh on the terrain.
    pub upper_leg_contact_steps: u32,
    /// Sum over steps of the base clearance, m.
    pub clearance_sum_m: f64,
}

impl GaitStats {
    /// Count one control step.
    pub fn push(&mut self, s: &GaitSample) {
        self.steps += 1;
        for (n, &down) in self.foot_contact_steps.iter_mut().zip(&s.feet) {
            *n += down as u32;
        }
        if let Some(support) = two_foot_support(&s.feet) {
            self.two_foot_steps += 1;
            self.diagonal_steps += (support == Support::Diagonal) as u32;
            self.lateral_steps += (support == Support::Lateral) as u32;
        }
        self.calf_contact_steps += (s.calves > 0) as u32;
        self.upper_leg_contact_steps += (s.upper_legs > 0) as u32;
        self.clearance_sum_m += s.clearance_m as f64;
    }

    /// The counts of `self` and `other` together.
    pub fn merged(mut self, other: &GaitStats) -> GaitStats {
        self.steps += other.steps;
        for (a, b) in self
            .foot_contact_steps
            .iter_mut()
            .zip(&other.foot_contact_steps)
        {
            *a += b;
        }
        self.two_foot_steps += other.two_foot_steps;
        self.diagonal_steps += other.diagonal_steps;
        self.lateral_steps += other.lateral_steps;
        self.calf_contact_steps += other.calf_contact_steps;
        self.upper_leg_contact_steps += other.upper_leg_contact_steps;
        self.clearance_sum_m += other.clearance_sum_m;
        self
    }

    fn share(k: u32, n: u32) -> f64 {
        if n == 0 {
            f64::NAN
        } else {
            k as f64 / n as f64
        }
    }

    /// Mean over the four feet of the fraction of steps the foot is down (NaN with no steps).
    pub fn duty_factor(&self) -> f64 {
        let down: u32 = self.foot_contact_steps.iter().sum();
        Self::share(down, 4 * self.steps)
    }

    /// Of the steps with exactly two feet down, the fraction on a diagonal pair (NaN if none).
    pub fn diagonal_share(&self) -> f64 {
        Self::share(self.diagonal_steps, self.two_foot_steps)
    }

    /// Of the steps with exactly two feet down, the fraction on a lateral pair (NaN if none).
    pub fn lateral_share(&self) -> f64 {
        Self::share(self.lateral_steps, self.two_foot_steps)
    }

    /// Fraction of steps with a calf on the terrain (NaN with no steps).
    pub fn calf_contact_share(&self) -> f64 {
        Self::share(self.calf_contact_steps, self.steps)
    }

    /// Fraction of steps with a hip or thigh on the terrain (NaN with no steps).
    pub fn upper_leg_contact_share(&self) -> f64 {
        Self::share(self.upper_leg_contact_steps, self.steps)
    }

    /// Mean base clearance over the steps, m (NaN with no steps).
    pub fn mean_clearance_m(&self) -> f64 {
        if self.steps == 0 {
            f64::NAN
        } else {
            self.clearance_sum_m / self.steps as f64
        }
    }
}

/// The figures `eval` reports for an episode or a cell, from [`GaitStats`]; serialised (and
/// written as columns) under the names of [`GaitSummary::COLUMNS`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GaitSummary {
    /// [`GaitStats::duty_factor`].
    pub duty_factor: f64,
    /// [`GaitStats::diagonal_share`] (NaN if no step had two feet down).
    pub diagonal_support_share: f64,
    /// [`GaitStats::lateral_share`] (NaN if no step had two feet down).
    pub lateral_support_share: f64,
    /// [`GaitStats::calf_contact_share`].
    pub calf_contact_share: f64,
    /// [`GaitStats::upper_leg_contact_share`].
    pub upper_leg_contact_share: f64,
    /// [`GaitStats::mean_clearance_m`], m.
    pub base_clearance_m: f64,
}

impl GaitSummary {
    /// Column names, in the order of [`GaitSummary::values`].
    pub const COLUMNS: [&'static str; 6] = [
        "duty_factor",
        "diagonal_support_share",
        "lateral_support_share",
        "calf_contact_share",
        "upper_leg_contact_share",
        "base_clearance_m",
    ];

    /// The figures in the order of [`GaitSummary::COLUMNS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.duty_factor,
            self.diagonal_support_share,
            self.lateral_support_share,
            self.calf_contact_share,
            self.upper_leg_contact_share,
            self.base_clearance_m,
        ]
    }
}

impl GaitStats {
    /// The reported figures of these counts.
    pub fn summary(&self) -> GaitSummary {
        GaitSummary {
            duty_factor: self.duty_factor(),
            diagonal_support_share: self.diagonal_share(),
            lateral_support_share: self.lateral_share(),
            calf_contact_share: self.calf_contact_share(),
            upper_leg_contact_share: self.upper_leg_contact_share(),
            base_clearance_m: self.mean_clearance_m(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(feet: [bool; 4]) -> GaitSample {
        GaitSample {
            feet,
            clearance_m: 0.3,
            ..Default::default()
        }
    }

    /// Contact sequences of a trot, a pace and a bound: two phases of two feet down, with an
    /// all-four-down step between them.
    fn cycle(a: [bool; 4], b: [bool; 4]) -> Vec<GaitSample> {
        [a, [true; 4], b, [true; 4]].map(sample).to_vec()
    }

    const T: bool = true;
    const F: bool = false;

    #[test]
    fn a_trot_supports_on_diagonals_a_pace_and_a_bound_do_not() {
        let trot = cycle([T, F, F, T], [F, T, T, F]);
        let pace = cycle([T, F, T, F], [F, T, F, T]);
        let bound = cycle([T, T, F, F], [F, F, T, T]);
        let stats = |seq: &[GaitSample]| {
            let mut g = GaitStats::default();
            for _ in 0..5 {
                seq.iter().for_each(|s| g.push(s));
            }
            g
        };
        let (t, p, b) = (stats(&trot), stats(&pace), stats(&bound));
        assert_eq!(
            (t.diagonal_share(), p.diagonal_share(), b.diagonal_share()),
            (1.0, 0.0, 0.0)
        );
        assert_eq!(
            (t.lateral_share(), p.lateral_share(), b.lateral_share()),
            (0.0, 1.0, 0.0)
        );
        // Each cycle: two steps of 2 feet, two of 4: every foot down 3 of 4 steps.
        for g in [t, p, b] {
            assert_eq!(g.steps, 20);
            assert_eq!(g.two_foot_steps, 10);
            assert!((g.duty_factor() - 0.75).abs() < 1e-12);
            assert!((g.mean_clearance_m() - 0.3).abs() < 1e-6);
        }
    }

    #[test]
    fn steps_without_exactly_two_feet_down_do_not_count_for_the_diagonal_share() {
        let mut g = GaitStats::default();
        for feet in [[T; 4], [F; 4], [T, T, T, F], [F, F, F, T]] {
            g.push(&sample(feet));
        }
        assert_eq!(g.two_foot_steps, 0);
        assert!(g.diagonal_share().is_nan() && g.lateral_share().is_nan());
        assert!((g.duty_factor() - 8.0 / 16.0).abs() < 1e-12);
    }

    #[test]
    fn leg_contacts_count_steps_not_links_and_merging_adds_the_counts() {
        let mut a = GaitStats::default();
        a.push(&GaitSample {
            calves: 3,
            upper_legs: 0,
            ..sample([T; 4])
        });
        a.push(&GaitSample {
            calves: 0,
            upper_legs: 2,
            clearance_m: 0.1,
            ..sample([T; 4])
        });
        assert_eq!((a.calf_contact_steps, a.upper_leg_contact_steps), (1, 1));
        assert_eq!(
            (a.calf_contact_share(), a.upper_leg_contact_share()),
            (0.5, 0.5)
        );
        let mut b = GaitStats::default();
        b.push(&sample([T, F, F, T]));
        let m = a.merged(&b);
        assert_eq!(m.steps, 3);
        assert_eq!(m.foot_contact_steps, [3, 2, 2, 3]);
        assert_eq!((m.two_foot_steps, m.diagonal_steps), (1, 1));
        assert!((m.calf_contact_share() - 1.0 / 3.0).abs() < 1e-12);
        assert!((m.mean_clearance_m() - (0.3 + 0.1 + 0.3) / 3.0).abs() < 1e-6);
        let empty = GaitStats::default();
        assert!(empty.duty_factor().is_nan() && empty.mean_clearance_m().is_nan());
    }
}
