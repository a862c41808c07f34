"""The text of ``python3 -m camproj``: what ``camproj info`` prints, from the module."""
from . import _camproj

def _mib(n: int) -> str:
    return f"{n / (1 << 20):.0f} MiB"


def info_text() -> str:
    """The version, the backends compiled in, the CPU backend's threads and SIMD level,
    the Vulkan devices with their limits and what backend 'auto' chooses, as the lines
    ``camproj info`` prints."""
    lines = [f"camproj {_camproj.library_version}",
             "backends compiled in: cpu" + (", vulkan" if _camproj.VULKAN_COMPILED_IN else "")]
    with _camproj.Context("cpu") as cpu:
        info = cpu.info
        lines.append(f"cpu backend: {info['threads']} threads, vectorised loops: {info['cpu_simd']}")
    if _camproj.VULKAN_COMPILED_IN:
        devices = _camproj.list_devices()
        lines.append(f"vulkan devices: {len(devices)}" if devices else "vulkan devices: none")
        for i, d in enumerate(devices):
            v = d["vulkan_api_version"]
            lines.append(f"  [{i}] {d['name']} ({d['type']}), Vulkan "
                         f"{v >> 22}.{(v >> 12) & 0x3ff}.{v & 0xfff}, vendor 0x{d['vendor_id']:04x} "
                         f"device 0x{d['device_id']:04x}")
            if not d["usable"]:
                lines.append(f"      not usable by camproj: {d['unusable_reason']}")
                continue
            lines.append(f"      subgroup size {d['subgroup_size']}, workgroup invocations <= "
                         f"{d['max_workgroup_invocations']}, workgroups x <= {d['max_workgroup_count_x']}")
            lines.append(f"      storage buffer range {_mib(d['max_storage_buffer_range'])}, allocation "
                         f"{_mib(d['max_memory_allocation'])}, device-local heap "
                         f"{_mib(d['device_local_bytes'])}, 2D images <= {d['max_image_dimension_2d']} px")
    with _camproj.Context("auto") as auto:
        lines.append(f"auto chooses: {auto.backend} ({auto.info['device_name']})")
    return "\n".join(lines) + "\n"
