//! The fast caster, a world step and a clearance query allocate nothing once warmed up.
#![allow(
    unsafe_code,
    reason = "a counting global allocator needs `unsafe impl GlobalAlloc`"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use gasnav_sim::{
    Action, FastCaster, LidarConfig, LidarScan, RobotModel, Scene, SceneConfig, World, WorldConfig,
};
use rand::SeedableRng;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations count: only the measured loop's, so the test harness's
    /// own threads (which may allocate while a slow run is timed) do not.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_clearance_and_fast_scan_do_not_allocate() {
    let scene = Scene::generate(&SceneConfig::dynamic(), 9).unwrap();
    let mut world =
        World::new(RobotModel::burger().unwrap(), scene, WorldConfig::default()).unwrap();
    let mut scan = LidarScan::new(&LidarConfig {
        range_noise_std_m: 0.03,
        ..Default::default()
    })
    .unwrap();
    let mut caster = FastCaster::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    world.scan(&mut caster, &mut scan, &mut rng).unwrap(); // warm-up grows the scratch
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut total = 0.0;
    COUNTED.with(|c| c.set(true));
    for i in 0..20 {
        world.step(Action::ALL[i % 4]);
        total += world.clearance_m();
        total += world.scan(&mut caster, &mut scan, &mut rng).unwrap().len() as f64;
    }
    COUNTED.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(total > 0.0);
    assert_eq!(
        after - before,
        0,
        "{} allocations in 20 steps",
        after - before
    );
}
