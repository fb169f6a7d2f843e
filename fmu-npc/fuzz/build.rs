// A logger callback for the fuzzed FMUs: FMI loggers are variadic C
// functions, which stable Rust cannot define.
fn main() {
    println!("cargo::rerun-if-changed=logger.c");
    cc::Build::new().file("logger.c").compile("fuzz_logger");
}
