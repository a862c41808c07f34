"""The text of ``python3 -m camproj``: what ``camproj info`` prints, from the module."""
from . import _camproj


def info_text() -> str:
    """The version, the CPU backend's threads and SIMD level, the Vulkan devices and what
    backend 'auto' chooses, as lines of text."""
    lines = [f"camproj {_camproj.library_version}"]
    with _camproj.Context("cpu") as cpu:
        info = cpu.info
        lines.append(f"cpu backend: {info['threads']} threads, vectorised loops: {info['cpu_simd']}")
    devices = _camproj.list_devices()
    lines.append(f"vulkan devices: {len(devices)}")
    for i, d in enumerate(devices):
        usable = "" if d["usable"] else f" (unusable: {d['unusable_reason']})"
        lines.append(f"  [{i}] {d['name']} ({d['type']}), storage buffer range "
                     f"{d['max_storage_buffer_range'] >> 20} MiB, device-local "
                     f"{d['device_local_bytes'] >> 20} MiB{usable}")
    with _camproj.Context("auto") as auto:
        lines.append(f"auto chooses: {auto.backend} ({auto.info['device_name']})")
    return "\n".join(lines) + "\n"
