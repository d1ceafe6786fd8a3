//! `cargo bench --bench trim`: the flight-point set-up beyond the AIC and one trim of the
//! reference aircraft at flight point 8 (`downwash bench trim` prints the same as a table).

use criterion::{Criterion, criterion_group, criterion_main};
use downwash::model::reference_aircraft;
use downwash::trim::{Manoeuvre, TrimSetup, trim};
use std::hint::black_box;

fn trim_benches(c: &mut Criterion) {
    let aircraft = reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let mut group = c.benchmark_group("trim");
    group.sample_size(10);
    group.bench_function("flight point set-up beyond the AIC", |b| {
        b.iter_batched(
            || setup.aerodynamics(7).unwrap(),
            |vlms| black_box(setup.flight_point_with(7, vlms).unwrap()),
            criterion::BatchSize::LargeInput,
        )
    });
    let point = setup.flight_point(7).unwrap();
    for manoeuvre in [Manoeuvre::PullUp, Manoeuvre::RollAndPull] {
        group.bench_function(format!("one trim {manoeuvre}"), |b| {
            b.iter(|| black_box(trim(&setup, &point, manoeuvre).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, trim_benches);
criterion_main!(benches);
