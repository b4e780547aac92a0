"""VTK's GPU volume ray caster as the rendering peer of `qs bench` (the paper's Table 1 row
"VTK (Voxel Grid)").

    render_vtk.py SPEC.json

SPEC (written by qs bench for one dataset): the raw u8/u16/u32 volume (x fastest), the image
size, the five standard views (eye, target, up, vertical field of view; qs/render.h), the
transfer function per value (rgb 0..1, opacity per voxel of path length, shown), the number
of timed frames per view and a folder for the images. The volume is rendered off screen
by vtkGPUVolumeRayCastMapper on the dense grid, voxel (i, j, k) centred at (i, j, k) + 0.5
as in the suite's frame, nearest-neighbour sampling (the values are labels), scalar opacity
per voxel of path length (unit distance 1), sample distance 0.5 voxels:
  composite  the transfer function as given (front-to-back emission-absorption, as ours)
  surface    every shown value opaque, gradient shading on: the first shown voxel, VTK's way
Each view gets two untimed frames, then `frames` timed ones (Render() + WaitForCompletion(),
perf_counter); ms per view is their median. Prints one JSON object on stdout. The OpenGL
window class comes from VTK_DEFAULT_OPENGL_WINDOW (qs bench sets vtkEGLRenderWindow: EGL
without an X server; Mesa's llvmpipe where there is no GPU).
"""
import json
import os
import statistics
import sys
import time

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util import numpy_support  # noqa: E402


def main():
    spec = json.load(open(sys.argv[1]))
    w, h, d = spec["dims"]
    dtype = {"u8": np.uint8, "u16": np.uint16, "u32": np.uint32}[spec["type"]]
    data = np.fromfile(spec["raw"], dtype=dtype)
    if data.size != w * h * d:
        raise SystemExit(f"render_vtk.py: {spec['raw']} holds {data.size} values, {w}x{h}x{d} expected")

    img = vtk.vtkImageData()
    img.SetDimensions(w, h, d)
    img.SetOrigin(0.5, 0.5, 0.5)
    img.SetSpacing(1, 1, 1)
    arr = numpy_support.numpy_to_vtk(data, deep=False)
    arr.SetName("value")
    img.GetPointData().SetScalars(arr)

    rw = vtk.vtkRenderWindow()
    rw.SetOffScreenRendering(1)
    rw.SetSize(spec["width"], spec["height"])
    ren = vtk.vtkRenderer()
    bg = spec.get("background", [0, 0, 0, 0])
    ren.SetBackground(bg[0], bg[1], bg[2])
    rw.AddRenderer(ren)

    mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(0.5)
    mapper.SetBlendModeToComposite()
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    ren.AddVolume(vol)

    def prop(surface):
        colour = vtk.vtkColorTransferFunction()
        opacity = vtk.vtkPiecewiseFunction()
        # A step per value: the same colour and opacity over (v - 0.49, v + 0.49), so that
        # the mapper's lookup table resolves every label exactly.
        for e in spec["tf"]:
            v = e["value"]
            o = (1.0 if surface else e["opacity"]) if e["shown"] else 0.0
            for x in (v - 0.49, v + 0.49):
                colour.AddRGBPoint(x, *e["rgb"])
                opacity.AddPoint(x, o)
        p = vtk.vtkVolumeProperty()
        p.SetColor(colour)
        p.SetScalarOpacity(opacity)
        p.SetScalarOpacityUnitDistance(1.0)
        p.SetInterpolationTypeToNearest()
        if surface:
            p.ShadeOn()
            p.SetAmbient(0.25)
            p.SetDiffuse(0.75)
            p.SetSpecular(0.0)
        else:
            p.ShadeOff()
        return p

    cam = ren.GetActiveCamera()
    out = {
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
        "window": rw.GetClassName(),
        "modes": {},
    }
    images = spec.get("images")
    if images:
        os.makedirs(images, exist_ok=True)
    for mode in ("surface", "composite"):
        vol.SetProperty(prop(mode == "surface"))
        per_view = []
        for i, view in enumerate(spec["views"]):
            cam.SetPosition(*view["eye"])
            cam.SetFocalPoint(*view["target"])
            cam.SetViewUp(*view["up"])
            cam.SetViewAngle(view["fov"])
            ren.ResetCameraClippingRange()
            for _ in range(2):
                rw.Render()
            rw.WaitForCompletion()
            ms = []
            for _ in range(spec["frames"]):
                t0 = time.perf_counter()
                rw.Render()
                rw.WaitForCompletion()
                ms.append(1e3 * (time.perf_counter() - t0))
            per_view.append(statistics.median(ms))
            if images:
                grab = vtk.vtkWindowToImageFilter()
                grab.SetInput(rw)
                grab.ReadFrontBufferOff()
                grab.Update()
                png = vtk.vtkPNGWriter()
                png.SetFileName(os.path.join(images, f"vtk_{mode}_view{i}.png"))
                png.SetInputConnection(grab.GetOutputPort())
                png.Write()
        out["modes"][mode] = {"ms_per_view": per_view}
    caps = rw.ReportCapabilities() or ""
    for line in caps.splitlines():
        if "OpenGL renderer string" in line:
            out["renderer"] = line.split(":", 1)[1].strip()
    if "renderer" not in out:
        out["renderer"] = "unknown"
    print(json.dumps(out))


if __name__ == "__main__":
    main()
