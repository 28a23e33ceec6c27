//! Copying a texture back to the CPU (native tests and screenshots).

use std::sync::mpsc::channel;
use std::time::Duration;

/// Reads a 2D `Rgba8Unorm` texture (usage `COPY_SRC`) into tightly packed RGBA rows,
/// top row first: `width * height * 4` bytes.
///
/// Blocks until the GPU is done (up to 30 s). Native only: on the web, `poll` does not
/// wait.
pub fn read_rgba8(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<u8>, String> {
    let (w, h) = (texture.width() as usize, texture.height() as usize);
    let unpadded = w * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
    let padded = unpadded.div_ceil(align) * align;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("cactus readback"),
        size: (padded * h) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
    let index = queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = channel();
    slice.map_async(wgpu::MapMode::Read, move |r| drop(tx.send(r)));
    device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: Some(Duration::from_secs(30)),
        })
        .map_err(|e| format!("GPU poll failed: {e}"))?;
    rx.recv()
        .map_err(|e| format!("readback channel closed: {e}"))?
        .map_err(|e| format!("buffer map failed: {e}"))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| format!("mapped range: {e}"))?;
    let mut out = Vec::with_capacity(unpadded * h);
    for row in data.chunks_exact(padded) {
        out.extend_from_slice(&row[..unpadded]);
    }
    Ok(out)
}
