"""Reads the binary frames that `sample_files_for_vtk_reader` (crates/io/tests/vtk.rs) wrote
with VTK's own XML readers and compares values with the ones the Rust test printed.

    mkdir -p /tmp/vtk-samples
    EBULLITION_VTK_DIR=/tmp/vtk-samples cargo test --release -p ebullition-io --test vtk sample_files
    python crates/io/tests/vtk_reader_check.py /tmp/vtk-samples

Needs the `vtk` package (pip install vtk). Exits non-zero on the first mismatch.
"""

import json
import os
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read(path, reader):
    reader.SetFileName(path)
    errors = vtk.vtkStringOutputWindow()
    vtk.vtkOutputWindow.SetInstance(errors)
    reader.Update()
    text = errors.GetOutput()
    assert "ERROR" not in text, f"{path}: {text}"
    return reader.GetOutput()


def close(got, want, rel, what):
    assert abs(got - want) <= rel * abs(want), f"{what}: {got!r} != {want!r}"


def main(folder):
    expect = json.load(open(os.path.join(folder, "expect.json")))
    for tag, rel in (("f64", 0.0), ("f32", 2.0**-24)):
        image = read(os.path.join(folder, f"fluid_{tag}.vti"), vtk.vtkXMLImageDataReader())
        assert image.GetDimensions() == (expect["nx"] + 1, expect["ny"] + 1, 1)
        cells = image.GetCellData()
        velocity = vtk_to_numpy(cells.GetArray("velocity"))
        assert velocity.shape == (expect["nx"] * expect["ny"], 3), velocity.shape
        close(float(velocity[77, 0]), expect["ux_77"], rel, f"{tag} ux[77]")
        close(float(velocity[77, 1]), expect["uy_77"], rel, f"{tag} uy[77]")
        assert float(velocity[77, 2]) == 0.0
        density = vtk_to_numpy(cells.GetArray("density"))
        close(float(density[9099]), expect["rho_9099"], rel, f"{tag} density[9099]")
        want_type = vtk.VTK_DOUBLE if tag == "f64" else vtk.VTK_FLOAT
        assert cells.GetArray("density").GetDataType() == want_type
        time = image.GetFieldData().GetArray("TimeValue")
        assert time.GetValue(0) == expect["time"], time.GetValue(0)

        grains = read(os.path.join(folder, f"grains_{tag}.vtp"), vtk.vtkXMLPolyDataReader())
        assert grains.GetNumberOfPoints() == 5000 and grains.GetNumberOfVerts() == 5000
        close(grains.GetPoint(4321)[0], expect["grain_x_4321"], rel, f"{tag} grain x")
        radius = vtk_to_numpy(grains.GetPointData().GetArray("radius"))
        close(float(radius[4321]), expect["grain_r_4321"], rel, f"{tag} grain radius")
        region = vtk_to_numpy(grains.GetPointData().GetArray("region"))
        assert list(region[:4]) == [0, 1, 1, 0], region[:4]

        bubbles = read(os.path.join(folder, f"bubbles_{tag}.vtp"), vtk.vtkXMLPolyDataReader())
        close(bubbles.GetPoint(1)[1], expect["bubble_y_1"], rel, f"{tag} bubble y")
        ids = vtk_to_numpy(bubbles.GetPointData().GetArray("id"))
        assert list(ids) == [0, 9], ids

        bonds = read(os.path.join(folder, f"bonds_{tag}.vtp"), vtk.vtkXMLPolyDataReader())
        assert bonds.GetNumberOfLines() == 3 and bonds.GetNumberOfPoints() == 6

        empty = read(os.path.join(folder, f"empty_{tag}.vtp"), vtk.vtkXMLPolyDataReader())
        assert empty.GetNumberOfPoints() == 0
        print(f"{tag}: VTK {vtk.vtkVersion.GetVTKVersion()} reads every file, values match")
    sand = os.path.join(folder, "sand_fast_f64.vti")
    if os.path.exists(sand):
        image = read(sand, vtk.vtkXMLImageDataReader())
        density = vtk_to_numpy(image.GetCellData().GetArray("density"))
        print(f"sand-fast: {image.GetDimensions()}, density {density.min()} .. {density.max()}")


if __name__ == "__main__":
    main(sys.argv[1])
