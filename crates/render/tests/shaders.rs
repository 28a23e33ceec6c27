//! Every WGSL shader parses and validates with naga, without a GPU.

#[test]
fn all_shaders_parse_and_validate() {
    assert!(cactus_render::shaders::ALL.len() >= 3);
    for (name, src) in cactus_render::shaders::ALL {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(src)));
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        );
        validator
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}.wgsl does not validate: {e:?}"));
        assert!(
            !module.entry_points.is_empty(),
            "{name}.wgsl has no entry point"
        );
    }
}

#[test]
fn a_broken_shader_is_rejected() {
    // Guards the test above: naga must actually report errors.
    let broken = "@fragment fn fs() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    let parsed = naga::front::wgsl::parse_str(broken);
    let invalid = match parsed {
        Err(_) => true,
        Ok(module) => naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .is_err(),
    };
    assert!(invalid);
}
