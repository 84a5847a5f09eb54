// Compiles the C logger shim: FMI's logger is variadic, which stable Rust cannot define.
fn main() {
    println!("cargo:rerun-if-changed=c/logger.c");
    cc::Build::new()
        .file("c/logger.c")
        .warnings(true)
        .compile("fuzzlogger");
}
