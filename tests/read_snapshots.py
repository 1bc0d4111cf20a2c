#!/usr/bin/env python3
"""Independent reader of a run folder's snapshots.h5 + snapshots.xdmf.

Reads the files the way a visualiser would (xml.etree for the XDMF, h5py for
the heavy data), not through coagflow's own code, and checks that:
  * the XDMF parses and is a Domain of temporal collections of uniform grids;
  * every DataItem names a dataset that exists in the .h5, with exactly the
    shape the XDMF declares and the number type / precision it declares;
  * topology sizes agree with the geometry (Polyvertex: N points; 3DSMesh:
    the point grid), attributes have one value (or vector) per point;
  * each grid's Time equals the `time` attribute of its HDF5 frame, the
    collections list the same frames, and times never decrease;
  * the frames in the .h5 are the frames the XDMF lists (or, with
    --allow-unlisted, the XDMF lists a prefix of them: a run killed after a
    frame reached the .h5 but before the XDMF was replaced);
  * the fluid cell centres follow the [i][j][k] = (x, y, z) order.
Exit status 0 when all holds, 1 otherwise (each problem printed), 2 for usage.

With --paraview (run it with pvpython) it also opens the XDMF with each of
ParaView's readers (XDMF Reader, Xdmf3ReaderS, Xdmf3ReaderT) and checks, at
every time step, that each particle and each fluid value sits at the point
the .h5 says (fluid: the value at a point equals the .h5 value of the cell
whose centre that point is), so a transposed grid cannot pass.

usage: read_snapshots.py RUN_DIR [--frames N] [--allow-unlisted] [--paraview]
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

try:
    import h5py
    import numpy as np
except ImportError as e:  # the C++ test checks for h5py before calling us
    print(f"read_snapshots: missing module: {e}", file=sys.stderr)
    sys.exit(3)

problems = []


def problem(msg):
    problems.append(msg)


def dims_of(item):
    return tuple(int(v) for v in item.get("Dimensions", "").split())


def check_item(item, run_dir, files, where):
    """Checks one DataItem; returns (shape, dataset) or (None, None)."""
    if item.get("Format") != "HDF":
        problem(f"{where}: DataItem Format is {item.get('Format')!r}, expected 'HDF'")
        return None, None
    text = (item.text or "").strip()
    if ":" not in text:
        problem(f"{where}: DataItem text {text!r} is not FILE:/PATH")
        return None, None
    fname, path = text.split(":", 1)
    full = os.path.join(run_dir, fname)
    if full not in files:
        if not os.path.exists(full):
            problem(f"{where}: heavy-data file {fname!r} does not exist")
            return None, None
        files[full] = h5py.File(full, "r")
    f = files[full]
    if path not in f:
        problem(f"{where}: {fname}:{path} does not exist")
        return None, None
    ds = f[path]
    if not isinstance(ds, h5py.Dataset):
        problem(f"{where}: {path} is not a dataset")
        return None, None
    declared = dims_of(item)
    if tuple(ds.shape) != declared:
        problem(f"{where}: {path} has shape {ds.shape}, the XDMF declares {declared}")
    number_type = item.get("NumberType", "Float")
    precision = int(item.get("Precision", "4"))
    kind = {"Float": "f", "Int": "i", "UInt": "u", "Char": "i", "UChar": "u"}.get(number_type)
    if kind is None or ds.dtype.kind != kind or ds.dtype.itemsize != precision:
        problem(f"{where}: {path} is {ds.dtype}, the XDMF declares {number_type} precision {precision}")
    data = ds[()]  # the data must read back whole
    if ds.dtype.kind == "f" and not np.all(np.isfinite(data)):
        problem(f"{where}: {path} holds non-finite values")
    return declared, ds


def check_grid(grid, run_dir, files, where):
    """Checks one uniform grid; returns its Time value and the HDF5 frame group name."""
    time_el = grid.find("Time")
    if time_el is None or time_el.get("Value") is None:
        problem(f"{where}: no <Time Value=...>")
        return None, None
    time = float(time_el.get("Value"))
    topo = grid.find("Topology")
    geom = grid.find("Geometry")
    if topo is None or topo.get("TopologyType") is None:
        problem(f"{where}: no Topology with a TopologyType")
        return time, None
    if geom is None or geom.get("GeometryType") != "XYZ":
        problem(f"{where}: Geometry must be XYZ (interleaved points)")
        return time, None
    gitem = geom.find("DataItem")
    if gitem is None:
        problem(f"{where}: Geometry has no DataItem")
        return time, None
    gshape, gds = check_item(gitem, run_dir, files, where + "/Geometry")
    if gshape is None:
        return time, None
    if gshape[-1] != 3:
        problem(f"{where}: geometry's last dimension is {gshape[-1]}, expected 3")
    kind = topo.get("TopologyType")
    if kind == "Polyvertex":
        n = int(topo.get("NumberOfElements", "-1"))
        if topo.get("NodesPerElement") != "1":
            problem(f"{where}: Polyvertex without NodesPerElement=\"1\"")
        if gshape != (n, 3):
            problem(f"{where}: {n} elements but geometry shape {gshape}")
        titem = topo.find("DataItem")
        if titem is None:
            problem(f"{where}: Polyvertex without a connectivity DataItem (Xdmf3 readers then make no cells)")
        else:
            tshape, tds = check_item(titem, run_dir, files, where + "/Topology")
            if tshape is not None and (tshape != (n,) or not np.array_equal(tds[()], np.arange(n))):
                problem(f"{where}: Polyvertex connectivity is not 0..{n - 1}")
        points = (n,)
    elif kind == "3DSMesh":
        points = dims_of(topo)
        if gshape[:-1] != points:
            problem(f"{where}: topology {points} but geometry shape {gshape}")
    else:
        problem(f"{where}: unexpected TopologyType {kind!r}")
        return time, None
    for attr in grid.findall("Attribute"):
        name = attr.get("Name")
        item = attr.find("DataItem")
        if item is None:
            problem(f"{where}/{name}: no DataItem")
            continue
        shape, _ = check_item(item, run_dir, files, f"{where}/{name}")
        if shape is None:
            continue
        if attr.get("Center") != "Node":
            problem(f"{where}/{name}: Center is {attr.get('Center')!r}, expected 'Node'")
        want = points + (3,) if attr.get("AttributeType") == "Vector" else points
        if shape != want:
            problem(f"{where}/{name}: shape {shape}, expected {want} for a {attr.get('AttributeType')}")
    # The one HDF5 frame group (/snapshots/<index>) this grid's data come from.
    groups = set()
    for item in grid.iter("DataItem"):
        parts = (item.text or "").strip().split(":", 1)[-1].split("/")
        if len(parts) > 3 and parts[1] == "snapshots":
            groups.add("/".join(parts[:3]))
    if len(groups) != 1:
        problem(f"{where}: data come from frame groups {sorted(groups)}, expected exactly one")
        return time, None
    return time, groups.pop()


def check_with_paraview(xdmf, f, collections):
    from paraview import simple, servermanager
    from vtkmodules.numpy_interface import dataset_adapter as dsa

    cells = int(f.attrs.get("cells", 0))
    box = float(f.attrs["box"])
    frames = [g for _, g in collections.get("particles", [])]
    times = [t for t, _ in collections.get("particles", [])]
    readers = {"XDMF Reader": lambda: simple.XDMFReader(FileNames=[xdmf]),
               "Xdmf3ReaderS": lambda: simple.Xdmf3ReaderS(FileName=[xdmf]),
               "Xdmf3ReaderT": lambda: simple.Xdmf3ReaderT(FileName=[xdmf])}
    for rname, make in readers.items():
        reader = make()
        got = [float(t) for t in (reader.TimestepValues or [])]
        if len(times) > 1 and not np.allclose(got, times, rtol=1e-12, atol=0):
            problem(f"ParaView {rname}: time steps {got}, expected {times}")
            continue
        for t, g in zip(times, frames):
            reader.UpdatePipeline(t)
            data = servermanager.Fetch(reader)
            it = data.NewIterator()
            it.InitTraversal()
            blocks = []
            while not it.IsDoneWithTraversal():
                blocks.append(dsa.WrapDataObject(it.GetCurrentDataObject()))
                it.GoToNextItem()
            where = f"ParaView {rname} t={t}"
            parts = [b for b in blocks if "radius" in b.PointData.keys()]
            fluid = [b for b in blocks if "pressure" in b.PointData.keys()]
            if len(parts) != 1 or len(fluid) != (1 if cells > 0 else 0):
                problem(f"{where}: {len(parts)} particle and {len(fluid)} fluid blocks")
                continue
            p = parts[0]
            n = f[g + "/particles/position"].shape[0]
            if p.VTKObject.GetNumberOfPoints() != n or p.VTKObject.GetNumberOfCells() != n:
                problem(f"{where}: particles have {p.VTKObject.GetNumberOfPoints()} points and "
                        f"{p.VTKObject.GetNumberOfCells()} cells, expected {n} and {n}")
                continue
            if not np.array_equal(np.array(p.Points), f[g + "/particles/position"][()]):
                problem(f"{where}: particle positions differ from the .h5")
            for name in ("velocity", "angular_velocity", "radius", "cluster_id", "wall_attached"):
                if not np.array_equal(np.array(p.PointData[name]), f[g + "/particles/" + name][()]):
                    problem(f"{where}: particle {name} differs from the .h5")
            if cells > 0:
                q = fluid[0]
                vq = q.VTKObject  # any vtkDataSet (a wrong topology may give image data)
                pts = np.array([vq.GetPoint(i) for i in range(vq.GetNumberOfPoints())])
                idx = np.floor(pts / (box / cells)).astype(int)
                if pts.shape != (cells ** 3, 3) or idx.min() < 0 or idx.max() >= cells:
                    problem(f"{where}: fluid points {pts.shape} are not the cell centres")
                    continue
                for name in ("velocity", "pressure", "volume_fraction"):
                    h5_values = f[g + "/fluid/" + name][()][idx[:, 0], idx[:, 1], idx[:, 2]]
                    if not np.array_equal(np.array(q.PointData[name]), h5_values):
                        problem(f"{where}: fluid {name} is not at its cell's position")
        simple.Delete(reader)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir")
    ap.add_argument("--frames", type=int, default=None, help="expected number of frames in the XDMF")
    ap.add_argument("--allow-unlisted", action="store_true",
                    help="the .h5 may hold frames after those the XDMF lists")
    ap.add_argument("--paraview", action="store_true",
                    help="also read the XDMF with ParaView's readers (run with pvpython)")
    args = ap.parse_args()

    xdmf = os.path.join(args.run_dir, "snapshots.xdmf")
    h5 = os.path.join(args.run_dir, "snapshots.h5")
    try:
        root = ET.parse(xdmf).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"read_snapshots: {xdmf} does not parse: {e}")
        return 1
    if root.tag != "Xdmf" or root.find("Domain") is None:
        print(f"read_snapshots: {xdmf} has no Xdmf/Domain")
        return 1
    try:
        f = h5py.File(h5, "r")
    except OSError as e:
        print(f"read_snapshots: {h5} does not open: {e}")
        return 1
    files = {os.path.join(args.run_dir, "snapshots.h5"): f}

    for key in ("box", "cells"):
        if key not in f.attrs:
            problem(f"snapshots.h5 lacks the root attribute {key!r}")
    cells = int(f.attrs.get("cells", 0))
    h5_frames = sorted(f["snapshots"].keys()) if "snapshots" in f else []

    collections = {}
    for grid in root.find("Domain").findall("Grid"):
        name = grid.get("Name")
        if grid.get("GridType") != "Collection" or grid.get("CollectionType") != "Temporal":
            problem(f"top-level grid {name!r} is not a temporal collection")
            continue
        entries = []
        for k, child in enumerate(grid.findall("Grid")):
            if child.get("GridType", "Uniform") != "Uniform":
                problem(f"{name}[{k}] is not a uniform grid")
                continue
            entries.append(check_grid(child, args.run_dir, files, f"{name}[{k}]"))
        collections[name] = entries

    listed = [g for _, g in collections.get("particles", [])]
    if h5_frames and "particles" not in collections:
        problem("the XDMF has no 'particles' collection")
    if (cells > 0) != ("fluid" in collections):
        problem(f"cells = {cells} but the XDMF {'lacks' if cells > 0 else 'has'} a 'fluid' collection")
    if "fluid" in collections:
        if [t for t, _ in collections["fluid"]] != [t for t, _ in collections["particles"]]:
            problem("the fluid and particle collections list different times")
        fluid_frames = [g for _, g in collections["fluid"]]
        if fluid_frames != listed:
            problem(f"the fluid collection reads frames {fluid_frames}, the particles {listed}")
    times = [t for t, _ in collections.get("particles", [])]
    if any(b < a for a, b in zip(times, times[1:])):
        problem(f"times decrease: {times}")
    for t, g in collections.get("particles", []):
        if g is None or g not in f:
            problem(f"frame group {g!r} missing from the .h5")
            continue
        for key in ("time", "tGphi", "step"):
            if key not in f[g].attrs:
                problem(f"{g} lacks attribute {key!r}")
        if "time" in f[g].attrs and float(f[g].attrs["time"]) != t:
            problem(f"{g}: XDMF Time {t!r} but attribute time {float(f[g].attrs['time'])!r}")
    listed_names = [g.split("/")[-1] for g in listed if g]
    if args.allow_unlisted:
        if h5_frames[:len(listed_names)] != listed_names:
            problem(f"the XDMF lists {listed_names}, not a prefix of the .h5 frames {h5_frames}")
    elif h5_frames != listed_names:
        problem(f"the .h5 holds frames {h5_frames}, the XDMF lists {listed_names}")
    if args.frames is not None and len(listed) != args.frames:
        problem(f"the XDMF lists {len(listed)} frames, expected {args.frames}")

    if cells > 0 and "grid/cell_centres" in f:
        box = float(f.attrs["box"])
        dx = box / cells
        centres = f["grid/cell_centres"][()]
        axis = (np.arange(cells) + 0.5) * dx
        ii, jj, kk = np.meshgrid(axis, axis, axis, indexing="ij")
        if not (np.allclose(centres[..., 0], ii) and np.allclose(centres[..., 1], jj)
                and np.allclose(centres[..., 2], kk)):
            problem("grid/cell_centres do not follow [i][j][k] = (x, y, z) at (index + 1/2) dx")

    if args.paraview:
        check_with_paraview(xdmf, f, collections)

    for p in problems:
        print(f"read_snapshots: {p}")
    if problems:
        return 1
    print(f"read_snapshots: OK, {len(listed)} frames, cells = {cells}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
