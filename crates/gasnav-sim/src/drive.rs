//! Differential drive: exact unicycle integration of constant wheel speeds.
//!
//! With wheel radius r, separation b and wheel speeds (w_l, w_r) rad/s the body moves with
//! v = r (w_l + w_r) / 2 (m/s) and turns at w = r (w_r - w_l) / b (rad/s). Constant (v, w) over dt
//! gives the closed form
//!
//! x' = x + v/w (sin(th + w dt) - sin th),  y' = y - v/w (cos(th + w dt) - cos th),  th' = th + w dt,
//!
//! and the straight line x' = x + v dt cos th, y' = y + v dt sin th when w = 0.

use crate::action::WheelSpeeds;
use crate::pose::Pose2;
use crate::robot::RobotModel;

/// Body velocity of a differential drive: forward speed (m/s) and yaw rate (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyVelocity {
    /// Forward speed along the robot x axis (m/s).
    pub linear_m_s: f64,
    /// Yaw rate, counter-clockwise positive (rad/s).
    pub angular_rad_s: f64,
}

impl BodyVelocity {
    /// Body velocity produced by `wheels` on `robot`.
    #[must_use]
    pub fn from_wheels(robot: &RobotModel, wheels: WheelSpeeds) -> Self {
        let r = robot.wheel_radius_m;
        Self {
            linear_m_s: 0.5 * r * (wheels.left_rad_s + wheels.right_rad_s),
            angular_rad_s: r * (wheels.right_rad_s - wheels.left_rad_s) / robot.wheel_separation_m,
        }
    }
}

/// Integrates a constant body velocity exactly over `dt_s` seconds.
#[must_use]
pub fn integrate_unicycle(pose: &Pose2, vel: BodyVelocity, dt_s: f64) -> Pose2 {
    let v = vel.linear_m_s;
    let w = vel.angular_rad_s;
    let th = pose.yaw_rad;
    let dth = w * dt_s;
    if dth.abs() < 1e-9 {
        // Second-order series of the arc; exact to rounding for |w dt| < 1e-9.
        let mid = th + 0.5 * dth;
        return Pose2::new(
            pose.x_m + v * dt_s * mid.cos(),
            pose.y_m + v * dt_s * mid.sin(),
            th + dth,
        );
    }
    let rho = v / w;
    Pose2::new(
        pose.x_m + rho * ((th + dth).sin() - th.sin()),
        pose.y_m - rho * ((th + dth).cos() - th.cos()),
        th + dth,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::action::Action;
    use approx::assert_relative_eq;

    #[test]
    fn forward_moves_r_w_dt() {
        let robot = RobotModel::burger().unwrap();
        let v = BodyVelocity::from_wheels(&robot, Action::Forward.wheel_speeds());
        assert_relative_eq!(v.linear_m_s, 0.165, epsilon = 1e-12);
        assert_relative_eq!(v.angular_rad_s, 0.0);
        let p = integrate_unicycle(&Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2), v, 0.5);
        assert_relative_eq!(p.x_m, 1.0, epsilon = 1e-12);
        assert_relative_eq!(p.y_m, 2.0825, epsilon = 1e-12);
    }

    #[test]
    fn turn_left_pivots_about_the_left_wheel() {
        let robot = RobotModel::burger().unwrap();
        let v = BodyVelocity::from_wheels(&robot, Action::TurnLeft.wheel_speeds());
        // w = 0.033 * 2.5 / 0.16 rad/s; the left wheel (at y = +b/2) stays put.
        let w = 0.033 * 2.5 / 0.16;
        assert_relative_eq!(v.angular_rad_s, w, epsilon = 1e-12);
        let start = Pose2::new(0.0, 0.0, 0.0);
        let end = integrate_unicycle(&start, v, 0.5);
        assert_relative_eq!(end.yaw_rad, w * 0.5, epsilon = 1e-12);
        let wheel_before = start.transform_point(&nalgebra::Point2::new(0.0, 0.08));
        let wheel_after = end.transform_point(&nalgebra::Point2::new(0.0, 0.08));
        assert_relative_eq!(wheel_before, wheel_after, epsilon = 1e-12);
    }

    #[test]
    fn many_small_steps_equal_one_big_step() {
        let vel = BodyVelocity {
            linear_m_s: 0.3,
            angular_rad_s: -1.1,
        };
        let start = Pose2::new(0.2, -0.4, 2.9);
        let one = integrate_unicycle(&start, vel, 0.5);
        let mut p = start;
        for _ in 0..10 {
            p = integrate_unicycle(&p, vel, 0.05);
        }
        assert_relative_eq!(p.x_m, one.x_m, epsilon = 1e-12);
        assert_relative_eq!(p.y_m, one.y_m, epsilon = 1e-12);
        assert_relative_eq!(p.yaw_rad, one.yaw_rad, epsilon = 1e-12);
    }
}
