//! `cargo bench --bench aero`: influence-matrix assembly and LU factorisation of the reference
//! aircraft at 920, 1840 and 4000 panels (half model with images, and the explicit full model),
//! and one pressure solve. `downwash bench aero` prints the same measurements as a table.

use criterion::{Criterion, criterion_group, criterion_main};
use downwash::aero::{Influence, Lattice, Symmetry};
use downwash::model::reference_aircraft_with_panels;
use faer::Par;
use std::hint::black_box;

fn aero(c: &mut Criterion) {
    let mut group = c.benchmark_group("aero");
    group.sample_size(10);
    for panels in [920, 1840, 4000] {
        let aircraft = reference_aircraft_with_panels(panels).unwrap();
        for full in [false, true] {
            let lattice = Lattice::new(&aircraft, full).unwrap();
            let model = if full { "full" } else { "half" };
            group.bench_function(format!("assemble+factor/{panels}/{model}"), |b| {
                b.iter(|| {
                    let influence =
                        Influence::assemble(&lattice, 0.78, Symmetry::Symmetric).unwrap();
                    black_box(influence.factor(Par::rayon(0)).unwrap())
                })
            });
            let vlm = Influence::assemble(&lattice, 0.78, Symmetry::Symmetric)
                .unwrap()
                .factor(Par::rayon(0))
                .unwrap();
            let w: Vec<f64> = lattice.panels.iter().map(|p| p.normal.z).collect();
            group.bench_function(format!("solve/{panels}/{model}"), |b| {
                b.iter(|| black_box(vlm.dcp(&w)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, aero);
criterion_main!(benches);
