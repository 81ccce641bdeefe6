//! Compiles the C side of the FFI tests (`c/*.c`, strict C99, no FMA contraction) against
//! `include/whitted.h`. The objects reference the `wt_*` symbols, which the linker resolves
//! from the whitted rlib (its `#[no_mangle]` functions, feature `capi`).
fn main() {
    let include = concat!(env!("CARGO_MANIFEST_DIR"), "/../include");
    println!("cargo:rerun-if-changed=c/wt_calls.c");
    println!("cargo:rerun-if-changed=../include/whitted.h");
    cc::Build::new()
        .file("c/wt_calls.c")
        .include(include)
        .std("c99")
        .flag("-pedantic")
        .flag("-ffp-contract=off")
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .compile("wt_ffi_calls");
    // The trace: its failure contract from C, a triangle scene through the 4-wide BVH, and
    // Whitted's scene exactly as examples/c builds it.
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/c");
    for f in [
        "c/wt_trace_calls.c",
        "c/wt_wide_calls.c",
        "../examples/c/whitted_scene.c",
        "../examples/c/whitted_scene.h",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    cc::Build::new()
        .file("c/wt_trace_calls.c")
        .file("c/wt_wide_calls.c")
        .file("../examples/c/whitted_scene.c")
        .include(include)
        .include(example)
        .std("c99")
        .flag("-pedantic")
        .flag("-ffp-contract=off")
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .compile("wt_ffi_trace");
}
