//! Compiles the C half of the FMU importer's callbacks (src/fmu/callbacks.c):
//! stable Rust cannot define the variadic fmi2CallbackLogger.

fn main() {
    println!("cargo::rerun-if-changed=src/fmu/callbacks.c");
    cc::Build::new()
        .file("src/fmu/callbacks.c")
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .compile("harness_fmu_callbacks");
}
