//! The four discrete actions of the paper (Sec. III, "Action Space"), one more that only a
//! safety layer executes ([`Action::Reverse`]), and wheel speeds.
//!
//! Each action is a pair of wheel angular speeds (left, right) in rad/s. The paper pairs
//! (2.5, 0) with "turn left", which turns a differential drive to the right; gasnav names the
//! actions by what they do (DESIGN.md): `TurnLeft` = (0, 2.5), `TurnRight` = (2.5, 0).

use serde::{Deserialize, Serialize};

/// Left and right wheel angular speeds in rad/s (positive = rolling forward).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelSpeeds {
    /// Left wheel angular speed (rad/s).
    pub left_rad_s: f64,
    /// Right wheel angular speed (rad/s).
    pub right_rad_s: f64,
}

impl WheelSpeeds {
    /// Creates wheel speeds from left and right angular speeds (rad/s).
    #[must_use]
    pub const fn new(left_rad_s: f64, right_rad_s: f64) -> Self {
        Self {
            left_rad_s,
            right_rad_s,
        }
    }
}

/// One of the paper's four discrete actions a_f, a_l, a_r, a_s, or [`Action::Reverse`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// a_f: both wheels at 5 rad/s.
    Forward,
    /// a_l: left wheel 0, right wheel 2.5 rad/s (turns counter-clockwise, i.e. left).
    TurnLeft,
    /// a_r: left wheel 2.5, right wheel 0 rad/s (turns clockwise, i.e. right).
    TurnRight,
    /// a_s: both wheels stopped.
    Stop,
    /// Not one of the paper's actions: both wheels at -5 rad/s (`Forward` backwards). No policy
    /// outputs it ([`Action::ALL`] and [`Action::COUNT`] are the paper's four, and
    /// [`Action::from_index`] never returns it); gasnav-task's safety shield may execute it to
    /// back away from a moving obstacle (its `ShieldConfig::evade_reverse`).
    Reverse,
}

impl Action {
    /// All actions in index order (the policy's output order).
    pub const ALL: [Action; 4] = [
        Action::Forward,
        Action::TurnLeft,
        Action::TurnRight,
        Action::Stop,
    ];

    /// Number of actions.
    pub const COUNT: usize = 4;

    /// The paper's four actions, then [`Action::Reverse`]: every action the simulator executes.
    pub const WITH_REVERSE: [Action; 5] = [
        Action::Forward,
        Action::TurnLeft,
        Action::TurnRight,
        Action::Stop,
        Action::Reverse,
    ];

    /// Index of the action in [`Action::ALL`]; [`Action::Reverse`], outside it, is
    /// [`Action::COUNT`].
    #[must_use]
    pub const fn index(self) -> usize {
        match self {
            Action::Forward => 0,
            Action::TurnLeft => 1,
            Action::TurnRight => 2,
            Action::Stop => 3,
            Action::Reverse => Action::COUNT,
        }
    }

    /// The action at `index` in [`Action::ALL`], or `None` when out of range.
    #[must_use]
    pub const fn from_index(index: usize) -> Option<Action> {
        match index {
            0 => Some(Action::Forward),
            1 => Some(Action::TurnLeft),
            2 => Some(Action::TurnRight),
            3 => Some(Action::Stop),
            _ => None,
        }
    }

    /// Lower-case name (`forward`, `turn_left`, `turn_right`, `stop`, `reverse`), as in CSV
    /// files.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Action::Forward => "forward",
            Action::TurnLeft => "turn_left",
            Action::TurnRight => "turn_right",
            Action::Stop => "stop",
            Action::Reverse => "reverse",
        }
    }

    /// The action named `name` by [`Action::as_str`], or `None`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Action> {
        Action::WITH_REVERSE
            .into_iter()
            .find(|a| a.as_str() == name)
    }

    /// The paper's wheel speeds (Sec. V-A) for this action; `Forward`'s negated for
    /// [`Action::Reverse`].
    #[must_use]
    pub const fn wheel_speeds(self) -> WheelSpeeds {
        match self {
            Action::Forward => WheelSpeeds::new(5.0, 5.0),
            Action::TurnLeft => WheelSpeeds::new(0.0, 2.5),
            Action::TurnRight => WheelSpeeds::new(2.5, 0.0),
            Action::Stop => WheelSpeeds::new(0.0, 0.0),
            Action::Reverse => WheelSpeeds::new(-5.0, -5.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_round_trips_and_rejects_out_of_range() {
        for (i, a) in Action::ALL.iter().enumerate() {
            assert_eq!(a.index(), i);
            assert_eq!(Action::from_index(i), Some(*a));
        }
        assert_eq!(Action::from_index(4), None);
        assert_eq!(Action::Reverse.index(), Action::COUNT);
        assert_eq!(Action::from_index(Action::Reverse.index()), None);
    }

    #[test]
    fn names_round_trip() {
        assert_eq!(Action::WITH_REVERSE[..Action::COUNT], Action::ALL);
        for a in Action::WITH_REVERSE {
            assert_eq!(Action::from_name(a.as_str()), Some(a));
        }
        assert_eq!(Action::from_name("left"), None);
    }

    #[test]
    fn wheel_speeds_match_design() {
        assert_eq!(Action::Forward.wheel_speeds(), WheelSpeeds::new(5.0, 5.0));
        assert_eq!(Action::TurnLeft.wheel_speeds(), WheelSpeeds::new(0.0, 2.5));
        assert_eq!(Action::TurnRight.wheel_speeds(), WheelSpeeds::new(2.5, 0.0));
        assert_eq!(Action::Stop.wheel_speeds(), WheelSpeeds::new(0.0, 0.0));
        assert_eq!(Action::Reverse.wheel_speeds(), WheelSpeeds::new(-5.0, -5.0));
    }
}
