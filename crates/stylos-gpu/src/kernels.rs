use std::{
    collections::HashMap,
    sync::{Arc, Mutex},
};

use crate::{
    context::GpuContext,
    error::{GpuError, Result},
};

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The source of a shader file, by its path relative to `shaders/` (for example `nn/gemm.wgsl`).
pub fn shader_source(file: &str) -> Option<&'static str> {
    SHADERS
        .iter()
        .find(|(name, _)| *name == file)
        .map(|(_, src)| *src)
}

/// The source of `file` with every `//!include other.wgsl` line replaced by that file (once each).
/// Includes go at the end of a file (WGSL declarations are order-free), so reported line numbers of
/// the including file stay true.
pub fn resolved_source(file: &str) -> Result<String> {
    let mut seen = Vec::new();
    let mut out = String::new();
    resolve_into(file, &mut seen, &mut out)?;
    Ok(out)
}

fn resolve_into(file: &str, seen: &mut Vec<String>, out: &mut String) -> Result<()> {
    if seen.iter().any(|s| s == file) {
        return Ok(());
    }
    seen.push(file.to_string());
    let source = shader_source(file).ok_or_else(|| GpuError::UnknownShader(file.to_string()))?;
    for line in source.lines() {
        match line.trim().strip_prefix("//!include ") {
            Some(inc) => resolve_into(inc.trim(), seen, out)?,
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    Ok(())
}

/// Every embedded shader file, as (path relative to `shaders/`, source).
pub fn shader_files() -> &'static [(&'static str, &'static str)] {
    SHADERS
}

/// A compiled compute pipeline. Binding convention: `@binding(0)` is the uniform parameter block,
/// storage buffers follow at 1, 2, ... in the order the op passes them.
#[derive(Debug)]
pub struct Kernel {
    pub(crate) pipeline: wgpu::ComputePipeline,
    pub(crate) layout: wgpu::BindGroupLayout,
    pub label: String,
}

type Key = (String, String, Vec<(String, u64)>);

/// Pipelines created once and cached by (file, entry point, override constants).
#[derive(Default)]
pub(crate) struct KernelCache {
    pipelines: Mutex<HashMap<Key, Arc<Kernel>>>,
    modules: Mutex<HashMap<String, wgpu::ShaderModule>>,
}

impl GpuContext {
    /// The pipeline for `entry` in `file`, specialised by WGSL `override` constants.
    pub fn kernel(
        &self,
        file: &str,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> Result<Arc<Kernel>> {
        let key: Key = (
            file.to_string(),
            entry.to_string(),
            constants
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_bits()))
                .collect(),
        );
        if let Some(k) = self
            .kernels
            .pipelines
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return Ok(k.clone());
        }
        let module = self.module(file)?;
        let label = if constants.is_empty() {
            format!("{file}:{entry}")
        } else {
            let c: Vec<String> = constants.iter().map(|(k, v)| format!("{k}={v}")).collect();
            format!("{file}:{entry}[{}]", c.join(","))
        };
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = self
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&label),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    zero_initialize_workgroup_memory: false,
                },
                cache: None,
            });
        check_scope(scope, file, entry)?;
        let layout = pipeline.get_bind_group_layout(0);
        let kernel = Arc::new(Kernel {
            pipeline,
            layout,
            label,
        });
        self.kernels
            .pipelines
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, kernel.clone());
        Ok(kernel)
    }

    fn module(&self, file: &str) -> Result<wgpu::ShaderModule> {
        if let Some(m) = self
            .kernels
            .modules
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(file)
        {
            return Ok(m.clone());
        }
        let source = resolved_source(file)?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(file),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        check_scope(scope, file, "(module)")?;
        self.kernels
            .modules
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(file.to_string(), module.clone());
        Ok(module)
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn check_scope(scope: wgpu::ErrorScopeGuard, file: &str, entry: &str) -> Result<()> {
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Pipeline {
            file: file.into(),
            entry: entry.into(),
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

#[cfg(target_arch = "wasm32")]
fn check_scope(scope: wgpu::ErrorScopeGuard, _file: &str, _entry: &str) -> Result<()> {
    // Errors surface through the device's uncaptured-error handler in the browser.
    drop(scope);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parses and validates every WGSL file (with its includes) and reports file:line on failure.
    #[test]
    fn every_shader_parses_and_validates() {
        use naga::valid::{Capabilities, ValidationFlags, Validator};
        let caps = Capabilities::SHADER_FLOAT16
            | Capabilities::SHADER_FLOAT16_IN_FLOAT32
            | Capabilities::SUBGROUP
            | Capabilities::SUBGROUP_BARRIER;
        let mut failures = Vec::new();
        assert!(!SHADERS.is_empty(), "no shaders embedded");
        for (file, _) in SHADERS {
            // Fragments are validated as part of the files that include them.
            if file.ends_with(".part.wgsl") {
                continue;
            }
            let source = resolved_source(file).unwrap();
            let path = format!("shaders/{file}");
            let module = match naga::front::wgsl::parse_str(&source) {
                Ok(m) => m,
                Err(e) => {
                    failures.push(e.emit_to_string_with_path(&source, &path));
                    continue;
                }
            };
            if let Err(e) = Validator::new(ValidationFlags::all(), caps).validate(&module) {
                failures.push(e.emit_to_string_with_path(&source, &path));
            }
        }
        assert!(
            failures.is_empty(),
            "{} shader(s) failed:\n{}",
            failures.len(),
            failures.join("\n")
        );
    }

    #[test]
    fn every_shader_names_its_crate() {
        for (file, src) in SHADERS {
            let head: String = src.lines().take(3).collect();
            assert!(
                head.contains("stylos-"),
                "shaders/{file}: the header comment must name the crate that owns it"
            );
        }
    }
}
