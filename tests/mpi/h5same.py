"""Compare two fpeg sweep files: every dataset bit for bit (NaN payloads
included), every attribute of every object, the same names in the same
creation order.  Root attributes that describe one run rather than its
results (times, history, threads, mpi_ranks) are left out.

    /usr/bin/python3 h5same.py A.h5 B.h5      (exit 0: same, 1: differ)
"""
import sys

import h5py
import numpy as np

RUN_ATTRS = {"start_time", "end_time", "history", "threads", "mpi_ranks"}


def attr_bytes(v):
    a = np.asarray(v)
    return a.dtype.str, a.shape, a.tobytes()


def differences(pa, pb):
    out = []
    with h5py.File(pa, "r") as a, h5py.File(pb, "r") as b:
        def walk(ga, gb, where):
            ka, kb = list(ga.keys()), list(gb.keys())
            if ka != kb:
                out.append(f"{where}: members {ka} vs {kb}")
                return
            for k in ka:
                oa, ob = ga[k], gb[k]
                name = f"{where}{k}"
                compare_attrs(oa, ob, name, skip=set())
                if isinstance(oa, h5py.Dataset):
                    if oa.dtype != ob.dtype or oa.shape != ob.shape:
                        out.append(f"{name}: {oa.dtype}{oa.shape} vs "
                                   f"{ob.dtype}{ob.shape}")
                    elif oa.chunks != ob.chunks or \
                            oa.compression != ob.compression:
                        out.append(f"{name}: storage differs")
                    elif oa[()].tobytes() != ob[()].tobytes():
                        out.append(f"{name}: values differ")
                else:
                    walk(oa, ob, name + "/")

        def compare_attrs(oa, ob, name, skip):
            na = [k for k in oa.attrs.keys() if k not in skip]
            nb = [k for k in ob.attrs.keys() if k not in skip]
            if na != nb:
                out.append(f"{name}: attributes {na} vs {nb}")
                return
            for k in na:
                if k in ("DIMENSION_LIST", "REFERENCE_LIST"):
                    continue  # object references: compared through names
                if attr_bytes(oa.attrs[k]) != attr_bytes(ob.attrs[k]):
                    out.append(f"{name}: attribute {k} differs")

        compare_attrs(a, b, "/", RUN_ATTRS)
        walk(a, b, "/")
        # dimension scales: the same scale names on every dimension
        def scales(f):
            d = {}
            def visit(n, o):
                if isinstance(o, h5py.Dataset):
                    d[n] = [[s.name for s in dim.values()] for dim in o.dims]
            f.visititems(visit)
            return d
        if scales(a) != scales(b):
            out.append("dimension scales differ")
    return out


if __name__ == "__main__":
    diff = differences(sys.argv[1], sys.argv[2])
    for d in diff:
        print(f"{sys.argv[1]} vs {sys.argv[2]}: {d}")
    sys.exit(1 if diff else 0)
