//! The embedded coefficient table: complete validation, and one node rebaked by the command in
//! its provenance gives the stored values (the full bake takes about an hour).

use baker::coefficients::{self, CoefficientGrid};
use translucent::CoefficientTable;
use translucent::extrapolate::default_coefficients;
use translucent::table;

#[test]
fn embedded_coefficients_validate_and_match_a_rebaked_node() {
    let t = default_coefficients();
    let full = CoefficientTable::try_from_bytes(t.table().bytes()).expect("valid table");
    assert_eq!(full.table().header(), t.table().header());
    assert!(t.table().provenance().contains("bake-coefficients"));
    let grid = CoefficientGrid::default_set();
    let h = *t.table().header();
    assert_eq!(
        (h.axes[0], h.axes[1], h.axes[2]),
        (grid.g, grid.s, grid.eta)
    );
    // The cheapest node to simulate: the lowest albedo (largest s), η = 1, the middle g node.
    let (ns, ne) = (grid.s.count as usize, grid.eta.count as usize);
    let k = (4 * ns + ns - 1) * ne;
    let fit = coefficients::fit_material(
        grid.material(k),
        grid.photons,
        &grid.theta_i,
        grid.seed + k as u64,
        2,
    )
    .unwrap();
    let (a, b, p) = fit.coefficients;
    for (c, x) in [a, b, p].into_iter().enumerate() {
        let scale = f64::from(h.channels[c].scale);
        let expect = table::decode_f16(table::encode_f16((x / scale) as f32));
        assert_eq!(
            t.table().stored(k * 3 + c).to_bits(),
            expect.to_bits(),
            "channel {c}"
        );
    }
}
