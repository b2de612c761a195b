"""Reads every frame of a run's output folder with VTK's own XML readers: each file must read
without an error, and each array must hold one tuple per point (or cell).

    ebullition run silt-fast --steps 100 --frame-every 50 --out /tmp/frames
    python crates/io/tests/vtk_folder_check.py /tmp/frames

Needs the `vtk` package (pip install vtk). Exits non-zero on the first failure.
"""
import sys, glob, os, vtk
from vtk.util.numpy_support import vtk_to_numpy
folder = sys.argv[1]
n = 0
for path in sorted(glob.glob(os.path.join(folder, "*.vt[ip]"))):
    reader = vtk.vtkXMLImageDataReader() if path.endswith(".vti") else vtk.vtkXMLPolyDataReader()
    errors = vtk.vtkStringOutputWindow(); vtk.vtkOutputWindow.SetInstance(errors)
    reader.SetFileName(path); reader.Update()
    assert "ERROR" not in errors.GetOutput(), (path, errors.GetOutput())
    out = reader.GetOutput()
    data = out.GetCellData() if path.endswith(".vti") or "bonds" in path else out.GetPointData()
    names = [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())]
    for name in names:
        a = vtk_to_numpy(data.GetArray(name))
        assert a.shape[0] == (out.GetNumberOfCells() if data is out.GetCellData() else out.GetNumberOfPoints()), (path, name)
    n += 1
    print(os.path.basename(path), out.GetNumberOfPoints(), names)
print(f"VTK {vtk.vtkVersion.GetVTKVersion()} read {n} files without error")
