//! The 100 × 100 N-region map over 10 cycles (Fig. 10), on the default rayon pool. Target: ≤ 2 s on 2 cores.

use com_mid::{ControllerKind, ControllerSet, LateralSimSettings, NRegionSettings, n_region};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_nregion(c: &mut Criterion) {
    let set = ControllerSet::default();
    let sim = LateralSimSettings::default();
    let nr = NRegionSettings {
        grid: 100,
        max_cycles: 10,
        ..Default::default()
    };
    let mut g = c.benchmark_group("n_region_100x100_10_cycles");
    g.sample_size(10);
    for kind in [ControllerKind::Oscillation, ControllerKind::Hybrid] {
        g.bench_function(kind.name(), |b| {
            b.iter(|| n_region(kind, &set, &sim, &nr).expect("valid"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_nregion);
criterion_main!(benches);
