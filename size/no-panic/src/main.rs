//! The no-panic proof: preparing a material from the embedded default tables, loading a table
//! handed over at run time, and evaluating (every option on) with inputs the optimiser cannot
//! see, in a binary whose panic handler calls a function that exists nowhere. If any panic path
//! (an index out of bounds, an overflow check, an `unwrap`) were left in that code after
//! optimisation, the handler would be reachable and the link would fail with an undefined
//! `translucent_can_panic`; `.ci/run` builds it for `thumbv7em-none-eabihf` and the host.
#![no_std]
#![no_main]

use core::hint::black_box;
use translucent::extrapolate::default_coefficients;
use translucent::{
    DensityTable, Evaluation, Geometry, Material, MultipleModel, Options, Prepared,
    default_density, default_profiles,
};

unsafe extern "C" {
    /// Defined nowhere: referencing it fails the link.
    fn translucent_can_panic() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe { translucent_can_panic() }
}

static RUNTIME_BYTES: [u8; 4] = [0; 4];

/// A baked table's values (zeros: the lookup's code, not its values, is what is proven; its
/// length behind `black_box`, so that the lookup of every grid is linked).
static BAKED: [u16; translucent::baked::Grid::Compact.len()] =
    [0; translucent::baked::Grid::Compact.len()];

/// Entry point.
#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let density = match DensityTable::try_from_bytes(black_box(&RUNTIME_BYTES[..])) {
        Ok(t) => t,
        Err(_) => default_density(),
    };
    let m: Material = black_box(Material {
        sigma_t: [0.164, 0.26, 1.192],
        albedo: [0.95; 3],
        g: 0.3,
        eta: 1.3,
    });
    let p = Prepared::new(&m, &density, &default_coefficients(), &default_profiles());
    let opts: Options = black_box(Options {
        samples: 8,
        multiple: true,
        multiple_model: MultipleModel::Profile,
        image_source: true,
        exit_tilt: true,
        // Behind black_box: both double-scattering models are linked (and, in no-panic,
        // proven free of panic paths).
        double_model: translucent::DoubleModel::Quadrature,
        // Behind black_box too: the rotated and the fixed nodes are both linked.
        rotation: Some(0.3),
    });
    loop {
        let geo: Geometry = black_box(Geometry {
            xi: translucent::Vec3::ZERO,
            wi: translucent::Vec3::new(0.5, 0.0, -0.866),
            xo: translucent::Vec3::new(1.0, 0.5, 0.0),
            wo: translucent::Vec3::new(0.1, 0.2, 0.97),
            n: translucent::Vec3::Z,
        });
        let e: Evaluation = p.evaluate(&geo, &opts);
        black_box(e);
        // The baked lookup, and a bake of one angle node of either grid (into a buffer on the
        // stack).
        let mut node = [0u16; translucent::baked::Grid::Fine.node_len()];
        let first: usize = black_box(3);
        black_box(translucent::baked::bake(
            &p,
            &opts,
            black_box(translucent::baked::Grid::Compact),
            black_box(20.0),
            first,
            &mut node,
        ));
        if let Ok(b) =
            translucent::baked::Baked::new(black_box(&BAKED[..]), 20.0, m.sigma_t, m.g, m.eta)
        {
            black_box(b.evaluate(&geo));
            // The batch (its four-lane set-up and the remainder).
            let geos = [geo; 7];
            let mut out = [[0.0f32; 3]; 7];
            let geos: &[translucent::Geometry] = black_box(&geos[..]);
            black_box(b.evaluate_many(geos, &mut out));
            black_box(out);
        }
        // A baked-table file: written, validated and unpacked (buffers behind black_box, so
        // their lengths are unknown and every path is linked).
        let mut file = [0u8; 16];
        let info = translucent::baked::FileInfo {
            grid: black_box(translucent::baked::Grid::Compact),
            material: m,
            r_max: 20.0,
            samples: 8,
        };
        let file: &mut [u8] = black_box(&mut file[..]);
        black_box(translucent::baked::write_file(black_box(&BAKED[..]), &info, file).is_ok());
        let mut codes = [0u16; 8];
        let codes: &mut [u16] = black_box(&mut codes[..]);
        let bytes: &[u8] = black_box(&RUNTIME_BYTES[..]);
        black_box(translucent::baked::read_codes(bytes, codes).is_ok());
        // A file's bytes looked up in place.
        if let Ok((b, _)) = translucent::baked::Baked::from_file(bytes) {
            black_box(b.evaluate(&geo));
            let geos = [geo; 5];
            let mut out = [[0.0f32; 3]; 5];
            let geos: &[translucent::Geometry] = black_box(&geos[..]);
            black_box(b.evaluate_many(geos, &mut out));
            black_box(out);
        }
    }
}
