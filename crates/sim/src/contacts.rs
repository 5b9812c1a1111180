//! Contact bookkeeping: what each collider is (kept in Rapier's `user_data`) and the
//! accumulation of robot-terrain contacts over the physics steps of a control step.

use rapier3d::prelude::{ColliderSet, NarrowPhase};

use crate::model::LinkGroup;
use crate::state::Contacts;

const ROBOT: u128 = 1 << 16;
const TERRAIN: u128 = 2 << 16;
const WALL: u128 = 1;

/// What a collider is, as stored in its `user_data`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ColliderTag {
    /// A robot part of `group` on leg `leg` (0 for the trunk and head).
    Robot { group: LinkGroup, leg: usize },
    /// A terrain piece; `wall` for [`Surface::Wall`](stairdog_terrain::Surface::Wall).
    Terrain { wall: bool },
}

impl ColliderTag {
    pub fn encode(self) -> u128 {
        match self {
            ColliderTag::Robot { group, leg } => {
                ROBOT | ((group.index() as u128) << 8) | leg as u128
            }
            ColliderTag::Terrain { wall } => TERRAIN | if wall { WALL } else { 0 },
        }
    }

    pub fn decode(data: u128) -> Option<ColliderTag> {
        match data & !0xffff {
            ROBOT => Some(ColliderTag::Robot {
                group: *LinkGroup::ALL.get(((data >> 8) & 0xff) as usize)?,
                leg: (data & 0xff) as usize,
            }),
            TERRAIN => Some(ColliderTag::Terrain {
                wall: data & WALL != 0,
            }),
            _ => None,
        }
    }
}

/// Robot-terrain contacts summed over physics steps: flags OR'ed, forces added up.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactAccumulator {
    sum: Contacts,
    steps: u32,
}

impl ContactAccumulator {
    pub fn clear(&mut self) {
        *self = ContactAccumulator::default();
    }

    /// Adds the contacts the solver resolved in the physics step just taken (`dt_s` long).
    pub fn add_step(&mut self, narrow_phase: &NarrowPhase, colliders: &ColliderSet, dt_s: f32) {
        self.steps += 1;
        for pair in narrow_phase.contact_pairs() {
            if !pair.has_any_active_contact() {
                continue;
            }
            let impulse = pair.total_impulse_magnitude();
            if impulse <= 0.0 {
                continue;
            }
            let tag = |h| {
                colliders
                    .get(h)
                    .and_then(|c| ColliderTag::decode(c.user_data))
            };
            // The solver's normal points from collider 1 to collider 2 and pushes 2 along it:
            // the force on the robot is along it if the robot is collider 2, against it if 1.
            let (robot, terrain, sign) = match (tag(pair.collider1), tag(pair.collider2)) {
                (Some(ColliderTag::Robot { group, leg }), Some(ColliderTag::Terrain { wall })) => {
                    ((group, leg), wall, -1.0)
                }
                (Some(ColliderTag::Terrain { wall }), Some(ColliderTag::Robot { group, leg })) => {
                    ((group, leg), wall, 1.0)
                }
                _ => continue,
            };
            let (group, leg) = robot;
            let force_n = impulse / dt_s;
            *self.sum.flag_mut(group, leg) = true;
            self.sum.wall |= terrain;
            self.sum.group_force_n[group.index()] += force_n;
            if group == LinkGroup::Foot {
                self.sum.foot_force_n[leg] += force_n;
                let f = pair.total_impulse() * (sign / dt_s);
                for (acc, x) in self.sum.foot_force_w_n[leg].iter_mut().zip([f.x, f.y, f.z]) {
                    *acc += x;
                }
            }
        }
    }

    /// The contacts of the steps added since the last [`clear`](Self::clear), forces averaged.
    pub fn mean(&self) -> Contacts {
        let mut c = self.sum;
        let n = self.steps.max(1) as f32;
        c.foot_force_n = c.foot_force_n.map(|f| f / n);
        c.foot_force_w_n = c.foot_force_w_n.map(|v| v.map(|f| f / n));
        c.group_force_n = c.group_force_n.map(|f| f / n);
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_round_trip() {
        for group in LinkGroup::ALL {
            for leg in 0..4 {
                let t = ColliderTag::Robot { group, leg };
                assert_eq!(ColliderTag::decode(t.encode()), Some(t));
            }
        }
        for wall in [false, true] {
            let t = ColliderTag::Terrain { wall };
            assert_eq!(ColliderTag::decode(t.encode()), Some(t));
        }
        assert_eq!(ColliderTag::decode(0), None);
    }
}
