use cactus_pick::Aabb;

fn unit_box() -> Aabb {
    Aabb {
        min: [0.0; 3],
        max: [1.0; 3],
    }
}

fn inv(d: [f32; 3]) -> [f32; 3] {
    d.map(|x| 1.0 / x)
}

#[test]
fn ray_entry_gives_the_entry_parameter() {
    let b = unit_box();
    let t = b.ray_entry([-2.0, 0.5, 0.5], inv([1.0, 0.0, 0.0]), f32::INFINITY);
    assert_eq!(t, Some(2.0));
    // Origin inside: entry clipped to 0.
    assert_eq!(
        b.ray_entry([0.5; 3], inv([0.0, 0.0, -1.0]), f32::INFINITY),
        Some(0.0)
    );
    // Pointing away, or out of range.
    assert_eq!(
        b.ray_entry([-2.0, 0.5, 0.5], inv([-1.0, 0.0, 0.0]), f32::INFINITY),
        None
    );
    assert_eq!(
        b.ray_entry([-2.0, 0.5, 0.5], inv([1.0, 0.0, 0.0]), 1.5),
        None
    );
    // Misses sideways.
    assert_eq!(
        b.ray_entry([-2.0, 1.5, 0.5], inv([1.0, 0.0, 0.0]), f32::INFINITY),
        None
    );
}

#[test]
fn axis_parallel_ray_on_a_slab_plane_still_enters() {
    // Origin exactly on the box's min-x plane with a zero x direction: 0 * inf is NaN.
    let b = unit_box();
    assert_eq!(
        b.ray_entry([0.0, 0.5, 3.0], inv([0.0, 0.0, -1.0]), f32::INFINITY),
        Some(2.0)
    );
    assert_eq!(
        b.ray_entry([1.0, 1.0, 3.0], inv([0.0, -0.0, -1.0]), f32::INFINITY),
        Some(2.0)
    );
    // A flat box (zero thickness in x), ray inside its plane.
    let flat = Aabb {
        min: [5.0, -1.0, -1.0],
        max: [5.0, 1.0, 1.0],
    };
    assert_eq!(
        flat.ray_entry([5.0, 0.0, 10.0], inv([0.0, 0.0, -1.0]), f32::INFINITY),
        Some(9.0)
    );
    assert_eq!(
        flat.ray_entry([5.001, 0.0, 10.0], inv([0.0, 0.0, -1.0]), f32::INFINITY),
        None
    );
}

#[test]
fn empty_box_behaviour() {
    let mut b = Aabb::EMPTY;
    assert!(b.is_empty());
    assert_eq!(b.half_area(), 0.0);
    assert_eq!(
        b.ray_entry([0.0; 3], inv([1.0, 1.0, 1.0]), f32::INFINITY),
        None
    );
    b.grow([1.0, 2.0, 3.0]);
    assert!(!b.is_empty());
    assert_eq!(b.extent(), [0.0; 3]);
    b.grow([f32::NAN, 0.0, 4.0]);
    assert_eq!(b.min, [1.0, 0.0, 3.0]);
    assert_eq!(b.max, [1.0, 2.0, 4.0]);
    assert_eq!(b.union(&Aabb::EMPTY), b);
    assert_eq!(unit_box().half_area(), 3.0);
    assert_eq!(unit_box().center(), [0.5; 3]);
}
