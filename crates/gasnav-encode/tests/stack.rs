//! Public-API tests of the frame stack and the two-channel frame encoder.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use gasnav_encode::{EncodeError, FrameEncoder, FrameStack, GuidanceConfig, RangeImageConfig};
use nalgebra::{Isometry2, Point2, Point3};

#[test]
fn reset_repeats_the_first_frame_and_push_drops_the_oldest() {
    let mut stack = FrameStack::new(2, 1, 2, 3).unwrap();
    assert!(matches!(
        stack.push(&[0.0; 4]),
        Err(EncodeError::StackNotReset)
    ));
    stack.reset(&[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(
        stack.as_slice(),
        &[1.0, 2.0, 3.0, 4.0, 1.0, 2.0, 3.0, 4.0, 1.0, 2.0, 3.0, 4.0]
    );
    stack.push(&[5.0; 4]).unwrap();
    stack.push(&[6.0; 4]).unwrap();
    assert_eq!(stack.frame(0).unwrap(), &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(stack.frame(1).unwrap(), &[5.0; 4]);
    assert_eq!(stack.newest(), &[6.0; 4]);
    assert!(stack.frame(3).is_none());
    stack.push(&[7.0; 4]).unwrap();
    assert_eq!(
        stack.as_slice(),
        &[5.0, 5.0, 5.0, 5.0, 6.0, 6.0, 6.0, 6.0, 7.0, 7.0, 7.0, 7.0]
    );
    // A new episode forgets the old frames.
    stack.reset(&[0.5; 4]).unwrap();
    assert!(stack.as_slice().iter().all(|&v| v == 0.5));
    assert!(matches!(
        stack.push(&[0.0; 3]),
        Err(EncodeError::BufferLength {
            expected: 4,
            actual: 3,
            ..
        })
    ));
    assert!(FrameStack::new(2, 0, 2, 3).is_err());
}

#[test]
fn frame_encoder_writes_e_then_k() {
    let range = RangeImageConfig {
        columns: 360,
        ..Default::default()
    };
    let mut enc = FrameEncoder::new(range, GuidanceConfig::default()).unwrap();
    assert_eq!(enc.shape(), (2, 16, 360));
    let (frame, stats, info) = enc
        .encode(
            &[Point3::new(2.0, 0.0, 0.0)],
            &Isometry2::identity(),
            &Point2::new(0.0, 6.0),
        )
        .unwrap();
    assert_eq!(frame.len(), 2 * 16 * 360);
    assert_eq!(stats.points_used, 1);
    let (e, k) = frame.split_at(16 * 360);
    assert!((e[8 * 360 + 180] - 2.0).abs() < 1e-6);
    assert!((k[270] - 0.5).abs() < 1e-6 && k[180] == 0.0);
    assert_eq!(info.band.unwrap().first_column, 260);
}
