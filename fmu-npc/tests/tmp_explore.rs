use fmu_npc::generator::Design;
use fmu_npc::stability::exact::LoopModel;
use fmu_npc::stability::switched::spectral_radius;
#[test]
fn explore() {
    let design = Design::new(
        &[1.0, -2.099, 1.0],
        &[-0.005041, -0.005041],
        1,
        &[1.0, 0.0683, 0.2201],
        &[-5.6419, -4.1665, -2.8598],
        2,
        1,
    )
    .unwrap();
    let s = LoopModel::new(&design, 1, 2).switched_system();
    let split = s.common_split();
    println!(
        "dim {} quotient {} common {} residual {:e}",
        s.dim(),
        split.quotient.dim(),
        split.common.nrows(),
        split.residual
    );
    println!("rho common {}", spectral_radius(&split.common));
    println!("quotient radii {:?}", split.quotient.spectral_radii());
    println!(
        "quotient lower {:?}",
        split.quotient.jsr_lower_bound(12, 20000, 400, 1)
    );
    let e1 = Design::new(
        &[1.0, -1.088, 0.2369],
        &[0.009201, 0.005709],
        1,
        &[1.0, -1.0],
        &[0.5, 0.1, 0.16],
        25,
        25,
    )
    .unwrap();
    for k in [2usize, 5, 25] {
        let s = LoopModel::new(&e1, 25, k).switched_system();
        let split = s.common_split();
        println!(
            "E1 K={k} dim {} quotient {} residual {:e} rho common {} quotient max radius {}",
            s.dim(),
            split.quotient.dim(),
            split.residual,
            spectral_radius(&split.common),
            split
                .quotient
                .spectral_radii()
                .iter()
                .cloned()
                .fold(0.0, f64::max)
        );
    }
}
#[test]
fn eig() {
    use fmu_npc::stability::exact::Mode;
    let design = Design::new(
        &[1.0, -2.099, 1.0],
        &[-0.005041, -0.005041],
        1,
        &[1.0, 0.0683, 0.2201],
        &[-5.6419, -4.1665, -2.8598],
        2,
        1,
    )
    .unwrap();
    let m = LoopModel::new(&design, 1, 2);
    // Simulate constant age 0 for 3000 steps: converges to the dominant eigenvector (0.9944 pair), then check the other modes' u rows.
    let mut x = m.initial_state(0.1);
    for _ in 0..3000 {
        x = m.matrix(Mode::Age(0)) * &x;
        x /= x.norm();
    }
    let base = x.len() - 1;
    let u0 = (m.matrix(Mode::Age(0)) * &x)[base];
    let u1 = (m.matrix(Mode::Age(1)) * &x)[base];
    let u2 = (m.matrix(Mode::Age(2)) * &x)[base];
    println!("age0 {u0} age1 {u1} age2 {u2}");
}
#[test]
fn eig1() {
    use fmu_npc::stability::exact::Mode;
    let e1 = Design::new(
        &[1.0, -1.088, 0.2369],
        &[0.009201, 0.005709],
        1,
        &[1.0, -1.0],
        &[0.5, 0.1, 0.16],
        25,
        25,
    )
    .unwrap();
    for k in [2usize, 5] {
        let m = LoopModel::new(&e1, 25, k);
        let mut x = m.initial_state(0.1);
        for _ in 0..3000 {
            x = m.matrix(Mode::Age(0)) * &x;
            x /= x.norm();
        }
        let base = x.len() - 1;
        let us: Vec<f64> = (0..=k)
            .map(|a| (m.matrix(Mode::Age(a)) * &x)[base])
            .collect();
        println!("K={k} {us:?}");
        let s = m.switched_system();
        println!("radii {:?}", s.spectral_radii());
    }
}
