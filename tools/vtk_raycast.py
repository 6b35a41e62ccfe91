#!/usr/bin/python3
"""Render a mesh with VTK's vtkUnstructuredGridVolumeRayCastMapper (what a ParaView user would pick) with
the camera, transfer function and size of a tetscan run, and print the median frame time as JSON.

Usage: vtk_raycast.py MESH.vtk STATS.json [--frames N] [--out IMAGE.png]
STATS.json is a `tetscan render --stats` file: its "scene" entry holds the view and transfer function used.
Needs python3-vtk9 and an X display (run under xvfb-run).
"""
import argparse
import json
import statistics
import time

import vtk  # noqa: E402  (python3-vtk9)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh")
    ap.add_argument("stats")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--out")
    args = ap.parse_args()
    stats = json.load(open(args.stats))
    scene = stats["scene"]
    view, tf = scene["view"], scene["transfer_function"]

    reader = vtk.vtkUnstructuredGridReader()
    reader.SetFileName(args.mesh)
    reader.Update()
    grid = reader.GetOutput()
    grid.GetPointData().SetActiveScalars(scene["field"])

    color = vtk.vtkColorTransferFunction()
    rgb = tf["RGBPoints"]
    for k in range(0, len(rgb), 4):
        color.AddRGBPoint(rgb[k], rgb[k + 1], rgb[k + 2], rgb[k + 3])
    opacity = vtk.vtkPiecewiseFunction()
    pts = tf["Points"]
    for k in range(0, len(pts), 4):
        opacity.AddPoint(pts[k], pts[k + 1])
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(tf["unit_distance"])
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    mapper.SetInputData(grid)
    # Full resolution, one ray per pixel: no interactive down-sampling.
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetImageSampleDistance(1.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    renderer.SetBackground(0, 0, 0)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.AddRenderer(renderer)
    window.SetSize(stats["width"], stats["height"])
    cam = renderer.GetActiveCamera()
    cam.SetPosition(*view["eye"])
    cam.SetFocalPoint(*view["target"])
    cam.SetViewUp(*view["up"])
    if view["projection"] == "perspective":
        cam.SetViewAngle(view["fov_y_deg"])
    else:
        cam.ParallelProjectionOn()
        cam.SetParallelScale(0.5 * view["height"])
    renderer.ResetCameraClippingRange()

    times = []
    window.Render()  # first frame builds the mapper's structures; timed separately
    for k in range(args.frames):
        mapper.Modified()  # force a full re-render, not a cached image
        volume.Modified()
        t0 = time.perf_counter()
        window.Render()
        times.append(time.perf_counter() - t0)
    if args.out:
        w2i = vtk.vtkWindowToImageFilter()
        w2i.SetInput(window)
        w2i.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(args.out)
        writer.SetInputConnection(w2i.GetOutputPort())
        writer.Write()
    print(json.dumps({"renderer": "vtkUnstructuredGridVolumeRayCastMapper", "vtk": vtk.vtkVersion.GetVTKVersion(),
                      "frames_s": times, "median_s": statistics.median(times),
                      "threads": mapper.GetNumberOfThreads()}))


if __name__ == "__main__":
    main()
