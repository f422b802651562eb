#!/usr/bin/env python3
"""Reads a folder of ParaView files (loom run --vtk, loom export --vtk) back with VTK's own
reader and writes what it found as JSON, for tests/experiments/vtk_output_test.cpp to check.

usage: vtk_read.py VTK_DIR REPORT.json
Every *.pvd is parsed (its DataSet entries: timestep, file); every .vtp it names is read with
vtkXMLPolyDataReader. Exit 77 when VTK's Python module is missing (Debian: python3-vtk9)."""
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError as e:  # python3-vtk9 not installed
    print("vtk_read.py: VTK's Python module is missing (%s): install python3-vtk9" % e, file=sys.stderr)
    sys.exit(77)


def arrays(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        values = [a.GetValue(k) for k in range(a.GetNumberOfValues())]
        finite = [v for v in values if math.isfinite(v)]
        out[a.GetName()] = {
            "components": a.GetNumberOfComponents(),
            "tuples": a.GetNumberOfTuples(),
            "all_finite": len(finite) == len(values),
            "min": min(finite) if finite else None,
            "max": max(finite) if finite else None,
            "first": values[: a.GetNumberOfComponents()],
        }
    return out


def read_vtp(path):
    errors = []
    reader = vtkXMLPolyDataReader()
    reader.AddObserver("ErrorEvent", lambda obj, ev: errors.append("error reading " + path))
    reader.AddObserver("WarningEvent", lambda obj, ev: errors.append("warning reading " + path))
    reader.SetFileName(path)
    reader.Update()
    pd = reader.GetOutput()
    time = None
    fd = pd.GetFieldData().GetArray("TimeValue")
    if fd is not None and fd.GetNumberOfTuples() == 1:
        time = fd.GetValue(0)
    return {
        "errors": errors,
        "points": pd.GetNumberOfPoints(),
        "cells": pd.GetNumberOfCells(),
        "polys": pd.GetNumberOfPolys(),
        "triangles": sum(1 for c in range(pd.GetNumberOfCells()) if pd.GetCell(c).GetNumberOfPoints() == 3),
        "point_data": arrays(pd.GetPointData()),
        "cell_data": arrays(pd.GetCellData()),
        "time_value": time,
        "first_point": list(pd.GetPoint(0)) if pd.GetNumberOfPoints() else None,
    }


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    folder, report_path = sys.argv[1], sys.argv[2]
    report = {"collections": {}, "files": {}}
    for name in sorted(os.listdir(folder)):
        if not name.endswith(".pvd"):
            continue
        root = ET.parse(os.path.join(folder, name)).getroot()
        entries = [{"time": float(d.get("timestep")), "file": d.get("file")} for d in root.iter("DataSet")]
        report["collections"][name[:-4]] = {"type": root.get("type"), "entries": entries}
        for e in entries:
            path = os.path.join(folder, e["file"])
            report["files"][e["file"]] = read_vtp(path) if os.path.exists(path) else {"errors": ["missing " + path]}
    with open(report_path, "w") as f:
        json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
