//! Every WGSL kernel in `kernels/` parses and validates with naga (the shader translator wgpu
//! uses, same version), with the capabilities WebGPU guarantees: a kernel that only compiles on
//! some drivers fails here, on any machine, GPU or not.

use std::path::Path;

fn validate(path: &Path) -> Result<(), String> {
    let source = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let module = naga::front::wgsl::parse_str(&source)
        .map_err(|e| format!("{}: {}", path.display(), e.emit_to_string(&source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| format!("{}: {}", path.display(), e.emit_to_string(&source)))?;
    Ok(())
}

#[test]
fn every_kernel_validates_with_naga() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("kernels");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("kernels/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    names.sort();
    let found: Vec<String> = names
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        found,
        ["basis", "influence", "pdhg"],
        "the three kernels of DESIGN.md"
    );
    let errors: Vec<String> = names.iter().filter_map(|p| validate(p).err()).collect();
    assert!(errors.is_empty(), "{}", errors.join("\n\n"));
}

#[test]
fn a_kernel_with_a_type_error_is_rejected() {
    // The check above can fail: naga rejects what a driver would.
    let source = "@compute @workgroup_size(1) fn main() { let a: f32 = 1u; }";
    let module = naga::front::wgsl::parse_str(source);
    assert!(module.is_err(), "a u32 assigned to an f32 must not parse");
}

/// The `pdhg` kernel ranks points as its CPU twin does: the same violation weight and dual
/// penalty factor, read from the kernel's source.
#[test]
fn the_pdhg_kernel_ranks_with_the_cpu_twins_constants() {
    use downwash::backend::cpu::pdhg::{DUAL_PENALTY, RANK_VIOLATION};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("kernels/pdhg.wgsl");
    let source = std::fs::read_to_string(&path).unwrap();
    let constant = |name: &str| -> f32 {
        let line = source
            .lines()
            .find(|l| l.starts_with(&format!("const {name}: f32 = ")))
            .unwrap_or_else(|| panic!("no f32 constant {name} in {}", path.display()));
        line.split('=')
            .nth(1)
            .unwrap()
            .trim()
            .trim_end_matches(';')
            .parse()
            .unwrap()
    };
    assert_eq!(constant("VIOLATION_RANK"), RANK_VIOLATION);
    assert_eq!(constant("DUAL_PENALTY"), DUAL_PENALTY);
}
