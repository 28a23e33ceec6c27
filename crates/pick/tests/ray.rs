use cactus_pick::Ray;

#[test]
fn between_reaches_the_target_at_t_one() {
    let r = Ray::between([1.0, 2.0, 3.0], [4.0, 6.0, 3.0]);
    assert_eq!(r.dir, [3.0, 4.0, 0.0]);
    assert_eq!(r.at(1.0), [4.0, 6.0, 3.0]);
    assert_eq!(r.at(0.5), [2.5, 4.0, 3.0]);
    assert_eq!(Ray::new([0.0; 3], [1.0, 0.0, 0.0]).at(2.0), [2.0, 0.0, 0.0]);
}
