//! Generates the EGM message types from `proto/egm.proto` with prost-build.
//! protox compiles the .proto into a descriptor set in Rust, so the build
//! needs no `protoc` on the machine.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("cargo:rerun-if-changed=proto/egm.proto");
    let descriptors = protox::compile(["proto/egm.proto"], ["proto"])?;
    prost_build::Config::new().compile_fds(descriptors)?;
    Ok(())
}
