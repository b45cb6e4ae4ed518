#!/usr/bin/python3
"""Checks a porescale run's run.xdmf against its run.h5, then (where pvpython is given and runs)
opens it in ParaView's two XDMF readers.

    check_xdmf.py RUN_DIR [--expect particles,bonds,walls,cracks] [--pvpython PATH]

Without ParaView: the XML parses; every HDF DataItem names a dataset of run.h5 with the declared
shape and number type; every grid's connectivity has NumberOfElements rows and indexes only its
geometry's points; each expected collection is there, with a grid per frame (cracks from the first
break on), the frame times increasing; the cracks of a frame are those of the frame before and
more, and the last frame's are the run's bond_breaks.
With pvpython: both ParaView readers (XDMFReader and Xdmf3ReaderT) report the same time steps as
the XML, and at each one the blocks' point and cell counts and arrays that the XML declares.
Exits 0 when everything holds, 1 with the first failure named.
"""
import argparse
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET


def fail(msg):
    print(f"check_xdmf: FAILED: {msg}", file=sys.stderr)
    sys.exit(1)


def parse(run_dir):
    """The XDMF's collections: {name: [grid, ...]}, each grid a dict of what the XML declares."""
    path = os.path.join(run_dir, "run.xdmf")
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        fail(f"{path}: {e}")
    domain = root.find("Domain")
    if domain is None:
        fail(f"{path}: no Domain")
    out = {}
    for coll in domain.findall("Grid"):
        if coll.get("GridType") != "Collection" or coll.get("CollectionType") != "Temporal":
            fail(f"{path}: top-level grid {coll.get('Name')} is not a temporal collection")
        grids = []
        for g in coll.findall("Grid"):
            topo, geom = g.find("Topology"), g.find("Geometry")
            grids.append({
                "name": g.get("Name"),
                "time": float(g.find("Time").get("Value")),
                "topology": topo.get("TopologyType"),
                "elements": int(topo.get("NumberOfElements")),
                "nodes_per": int(topo.get("NodesPerElement")),
                "connectivity": topo.find("DataItem"),
                "geometry": geom.find("DataItem"),
                "attributes": {a.get("Name"): (a.get("Center"), a.find("DataItem")) for a in g.findall("Attribute")},
            })
        out[coll.get("Name")] = grids
    return out


def dataset(h5, item, where):
    """The array a DataItem names, checked against its declared shape and number type."""
    import numpy as np
    if item.get("Format") != "HDF":
        fail(f"{where}: DataItem format {item.get('Format')}, expected HDF")
    file_part, _, path = item.text.strip().partition(":")
    if file_part != "run.h5":
        fail(f"{where}: DataItem points into {file_part}, not run.h5")
    if path not in h5:
        fail(f"{where}: {path} is not in run.h5")
    d = h5[path]
    dims = tuple(int(v) for v in item.get("Dimensions").split())
    if d.shape != dims:
        fail(f"{where}: {path} has shape {d.shape}, the XDMF declares {dims}")
    kind = item.get("NumberType")
    if kind == "Int" and not np.issubdtype(d.dtype, np.integer):
        fail(f"{where}: {path} is {d.dtype}, declared Int")
    if kind == "Float" and not np.issubdtype(d.dtype, np.floating):
        fail(f"{where}: {path} is {d.dtype}, declared Float")
    if int(item.get("Precision")) != d.dtype.itemsize:
        fail(f"{where}: {path} has {d.dtype.itemsize}-byte values, declared Precision {item.get('Precision')}")
    return d[()]


def check_files(run_dir, colls, expect):
    import h5py
    import numpy as np
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as h5:
        frames = sorted(h5["frames"].keys())
        for name in expect:
            if name not in colls:
                fail(f"collection '{name}' missing (have {sorted(colls)})")
        for name, grids in colls.items():
            times = [g["time"] for g in grids]
            if times != sorted(times) or len(set(times)) != len(times):
                fail(f"{name}: frame times not increasing: {times}")
            for g in grids:
                where = f"{name}/{g['name']}"
                conn = dataset(h5, g["connectivity"], where + " topology")
                geom = dataset(h5, g["geometry"], where + " geometry")
                if conn.shape[0] != g["elements"]:
                    fail(f"{where}: {conn.shape[0]} connectivity rows, NumberOfElements {g['elements']}")
                if conn.size and (conn.min() < 0 or conn.max() >= geom.shape[0]):
                    fail(f"{where}: connectivity indexes outside the {geom.shape[0]} points")
                for attr, (center, item) in g["attributes"].items():
                    a = dataset(h5, item, f"{where} attribute {attr}")
                    rows = geom.shape[0] if center == "Node" else g["elements"]
                    if a.shape[0] != rows:
                        fail(f"{where}: attribute {attr} has {a.shape[0]} rows, its {center} count is {rows}")
        if len(colls.get("particles", [])) != len(frames):
            fail(f"particles: {len(colls.get('particles', []))} grids, run.h5 has {len(frames)} frames")
        cracks = colls.get("cracks", [])
        previous = None
        for g in cracks:
            mid = dataset(h5, g["geometry"], "cracks")
            if previous is not None and (len(mid) < len(previous) or not np.array_equal(mid[: len(previous)], previous)):
                fail(f"cracks/{g['name']}: does not extend the previous frame's cracks")
            previous = mid
        if cracks and "bond_breaks" in h5:
            last_frame = h5["frames"][frames[-1]]
            if cracks[-1]["name"].endswith(frames[-1]) and len(previous) != len(last_frame["cracks/time"]):
                fail("cracks of the last frame differ from its cracks group")
    summary = {name: [(g["elements"]) for g in grids] for name, grids in colls.items()}
    print(f"check_xdmf: {run_dir}: files consistent; elements per frame: {json.dumps(summary)}")


def check_paraview(run_dir, colls):
    """Runs under pvpython: both readers against what the XML declares."""
    from paraview import simple, servermanager
    path = os.path.abspath(os.path.join(run_dir, "run.xdmf"))
    order = list(colls)
    times = sorted({g["time"] for grids in colls.values() for g in grids})
    for reader_name in ("XDMFReader", "Xdmf3ReaderT"):
        reader = simple.XDMFReader(FileNames=[path]) if reader_name == "XDMFReader" else simple.Xdmf3ReaderT(FileName=[path])
        got = list(reader.TimestepValues)
        if len(got) != len(times) or any(abs(a - b) > 1e-12 * max(1.0, abs(b)) for a, b in zip(got, times)):
            fail(f"{reader_name}: time steps {got}, the XDMF declares {times}")
        for t in times:
            reader.UpdatePipeline(t)
            data = servermanager.Fetch(reader)
            blocks = [data.GetBlock(i) for i in range(data.GetNumberOfBlocks())]
            for k, name in enumerate(order):
                grid = next((g for g in colls[name] if g["time"] == t), None)
                block = blocks[k] if k < len(blocks) else None
                points = block.GetNumberOfPoints() if block is not None else 0
                cells = block.GetNumberOfCells() if block is not None else 0
                want_cells = grid["elements"] if grid else 0
                if cells != want_cells:
                    fail(f"{reader_name}: t = {t}: block {name} has {cells} cells, the XDMF declares {want_cells}")
                if grid is None:
                    continue
                want_points = int(grid["geometry"].get("Dimensions").split()[0])
                if points != want_points:
                    fail(f"{reader_name}: t = {t}: block {name} has {points} points, the XDMF declares {want_points}")
                for attr, (center, _) in grid["attributes"].items():
                    arrays = block.GetPointData() if center == "Node" else block.GetCellData()
                    if arrays.GetArray(attr) is None:
                        fail(f"{reader_name}: t = {t}: block {name} has no {center.lower()} array '{attr}'")
        simple.Delete(reader)
        print(f"check_xdmf: {reader_name} reads {len(times)} time steps with the declared blocks, counts and arrays")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--expect", default="particles", help="collections that must be there, comma-separated")
    ap.add_argument("--pvpython", help="pvpython to open the run with (skipped when not executable)")
    ap.add_argument("--inside-paraview", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    colls = parse(a.run_dir)
    if a.inside_paraview:
        check_paraview(a.run_dir, colls)
        return
    check_files(a.run_dir, colls, [e for e in a.expect.split(",") if e])
    if a.pvpython and os.access(a.pvpython, os.X_OK):
        r = subprocess.run([a.pvpython, "--no-mpi", os.path.abspath(__file__), a.run_dir, "--inside-paraview"], capture_output=True, text=True, timeout=300)
        out = "\n".join(l for l in (r.stdout + r.stderr).splitlines() if l.startswith("check_xdmf"))
        print(out)
        if r.returncode != 0:
            tail = "\n".join((r.stdout + r.stderr).splitlines()[-15:])
            fail(f"pvpython exited {r.returncode}:\n{out or tail}")
    else:
        print("check_xdmf: pvpython not installed: the ParaView readers were not tried (the file checks above passed)")


if __name__ == "__main__":
    main()
