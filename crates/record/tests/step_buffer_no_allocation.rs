//! The servo side of logging never allocates: a counting global allocator around every push,
//! with a positive control that proves the counter sees allocations.

use zerog_record::{StepSample, step_buffer};

#[path = "../../../tests/support/counting_allocator.rs"]
mod counting_allocator;

use counting_allocator::allocations_during;

#[test]
fn push_does_not_allocate_whether_the_buffer_has_room_or_not() {
    let (buffer, drain) = step_buffer::<6>(64);
    let mut sample = StepSample::<6>::default();
    // Into an empty buffer, then past full (the drop path), then after the drain took some.
    let pushes = allocations_during(|| {
        for k in 0..100u64 {
            sample.t_ns = k;
            std::hint::black_box(buffer.push(&sample));
        }
    });
    assert_eq!(pushes, 0);
    assert_eq!(buffer.dropped(), 36);
    // The drain side may allocate; it runs off the servo path.
    for _ in 0..10 {
        assert!(drain.try_take().is_some());
    }
    let after_drain = allocations_during(|| {
        for _ in 0..10 {
            std::hint::black_box(buffer.push(&sample));
        }
    });
    assert_eq!(after_drain, 0);
    // Positive control: the counter sees an allocation.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 64]))) > 0);
}
