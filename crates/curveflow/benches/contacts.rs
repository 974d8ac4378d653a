//! The contact search of a region's topology, ns per node so that linear cost shows as a
//! flat line: one circle of n nodes at the watch's widened contact distance (1.5 spacings),
//! which finds no pair, searched with the reconnection's order (`find`, a comparison sort
//! of the cells) and in any order (`find_any_order`, a radix sort), the one the region's
//! steps use between reconnections.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use curveflow::shapes;
use curveflow::topology::contacts::{ContactFinder, Layout};

const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];
const THETA: f64 = 1.5;

fn search(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact_search");
    group
        .measurement_time(Duration::from_secs(2))
        .sample_size(10);
    for n in SIZES {
        let circle = shapes::circle(n, 1.0);
        let layout = Layout {
            x: circle.x(),
            y: circle.y(),
            start: &[0],
            len: &[n],
        };
        let mut finder = ContactFinder::default();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("find", n), &n, |b, _| {
            b.iter(|| black_box(finder.find(&layout, THETA, 2).len()))
        });
        group.bench_with_input(BenchmarkId::new("find_any_order", n), &n, |b, _| {
            b.iter(|| black_box(finder.find_any_order(&layout, THETA, 2).len()))
        });
    }
    group.finish();
}

criterion_group!(benches, search);
criterion_main!(benches);
