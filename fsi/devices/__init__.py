"""Devices: one module each (its geometry builder, boundary roles, conditions, accepted keys and
observables), registered in the table below by the name `geometry.device` gives."""

from __future__ import annotations

from fsi.devices import (
    channel,
    channel_3d,
    couette,
    fits,
    membrane_3d,
    mesh_file,
    shallow_channel,
    turek_hron,
)
from fsi.devices.base import Device, Domain
from fsi.scene import Scene, SceneError

DEVICES: dict[str, Device] = {
    module.DEVICE.name: module.DEVICE
    for module in (channel, couette, membrane_3d, turek_hron, mesh_file, channel_3d,
                   shallow_channel)
}


def device_for(scene: Scene, solving: bool = True) -> Device:
    """The scene's device, after checking that the scene asks it only for what it has and
    that its mesh (and, `solving`, its solve) fits this machine (a SceneError of one line
    naming the key and value otherwise), before anything is meshed."""
    name = scene.geometry.device
    device = DEVICES.get(name)
    if device is None:
        raise SceneError(f"scene key 'geometry.device' = {name!r} must be one of "
                         f"{', '.join(map(repr, DEVICES))}")
    if scene.pressure_controlled and not device.pressure_inlet:
        takes = ", ".join(n for n, d in DEVICES.items() if d.pressure_inlet)
        raise SceneError(f"scene key 'fluid.inlet_pressure' = {scene.fluid.inlet_pressure!r} "
                         f"is not for the {name} device ({takes} take it)")
    device.accept(scene)
    fits.check(device, scene, solving=solving)
    return device


__all__ = ["DEVICES", "Device", "Domain", "device_for"]
