//! One controller update (the 1 kHz tick of the closed loop), per controller. Target: ≤ 1 µs.

use biped_core::Side;
use std::hint::black_box;

use com_mid::{ControllerKind, ControllerSet, HeightController, LateralState, NominalOrbit};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_update(c: &mut Criterion) {
    let set = ControllerSet::default();
    let o = NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("orbit");
    let mut g = c.benchmark_group("update");
    for kind in ControllerKind::ALL {
        let mut ctrl = kind.build(&set).expect("valid settings");
        let mut t = 0.0;
        let mut k = 0u32;
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                // A slightly disturbed state moving along the step, new step every 350 ticks.
                k = (k + 1) % 350;
                if k == 0 {
                    t = 0.0;
                    ctrl.start_step(&o);
                } else {
                    t += 0.001;
                }
                let x = LateralState::new(o.y0_rel + 0.005 + 0.01 * t, o.ydot0 - 1.1 * t);
                black_box(ctrl.update(black_box(x), black_box(&o), black_box(t)))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_update);
criterion_main!(benches);
