"""One case of a dupin sweep (docs/sweep.md): writes the case's design (or mesh), runs dupin, and
records the exit code, the error message, the wall time and the figures of the JSON files dupin
wrote into result.json. A failed run is recorded, not raised: this script exits 0 whenever it could
write result.json, so one failed case never fails the study.

Usage: python3 run_case.py CASE.json RESULT.json THREADS   (written by `dupin sweep` into DIR/scripts)
"""
import json
import os
import shlex
import subprocess
import sys
import time


def write_json_atomically(path, doc, sort_keys=True):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=sort_keys)
        f.write("\n")
    os.replace(tmp, path)


def option_args(options):
    """{"layers": 2, "cas": true, "invert": [1, 2, 3, 4]} -> --layers 2 --cas --invert 1,2,3,4."""
    args = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, list):
            args += [flag, ",".join(repr(v) if isinstance(v, float) else str(v) for v in value)]
        else:
            args += [flag, repr(value) if isinstance(value, float) else str(value)]
    return args


def error_message(stderr):
    """The line dupin's main() prints for a failure (dupin: error / failed / internal error), else the last line."""
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    for line in reversed(lines):
        if line.startswith(("dupin: error", "dupin: failed", "dupin: internal error")):
            return line
    return lines[-1] if lines else ""


COMMANDS = []


def run(command, folder, name):
    """Runs command, keeps its output in folder/name.stdout.txt / name.stderr.txt; the command line
    is kept for results.csv with `dupin` for the program and file names relative to the case folder."""
    shown = ["dupin" if i == 0 else os.path.relpath(a, folder) if a.startswith(folder + os.sep) else a
             for i, a in enumerate(command)]
    if len(shown) > 2 and shown[1] == "--threads":
        del shown[1:3]
    COMMANDS.append(shlex.join(shown))
    t0 = time.monotonic()
    p = subprocess.run(command, capture_output=True, text=True)
    seconds = time.monotonic() - t0
    with open(os.path.join(folder, name + ".stdout.txt"), "w") as f:
        f.write(p.stdout)
    with open(os.path.join(folder, name + ".stderr.txt"), "w") as f:
        f.write(p.stderr)
    return p, seconds


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def shell_metrics(out):
    """Figures of volume.json and cas.json (docs/volume-json.md, docs/cas-json.md)."""
    m = {}
    cas = load(os.path.join(out, "cas.json"))
    if cas:
        cm = cas.get("metrics", {})
        for key in ("num_vertices", "num_faces", "num_edges"):
            m[key] = cm.get(key)
        for key in ("max_face_circularity", "s_cons", "s_symm", "max_turning_deg"):
            m["cas_" + key] = cm.get(key)
    vol = load(os.path.join(out, "volume.json"))
    if vol:
        vm = vol.get("metrics", {})
        for key in ("num_layers", "num_cells", "total_volume", "min_cell_volume", "max_face_circularity",
                    "max_thickness_error", "rms_thickness_error", "max_cell_orthogonality_error", "max_holonomy",
                    "min_jacobian_ratio", "min_thickness_ratio"):
            m[key] = vm.get(key)
        for s in vol.get("solve", []):
            k = s.get("layer")
            m[f"layer{k}_max_thickness_error"] = s.get("max_thickness_error")
            m[f"layer{k}_max_circularity"] = s.get("max_circularity")
        per_layer = {}
        for cell in vol.get("cells", []):
            if isinstance(cell, dict) and "layer" in cell and "volume" in cell:
                per_layer[cell["layer"]] = per_layer.get(cell["layer"], 0.0) + cell["volume"]
        for k in sorted(per_layer):
            m[f"layer{k}_volume"] = per_layer[k]
    return m


def dof_key(name):
    if "cyclidic" in name:
        return "cas_cyclidic"
    if "orthogonal" in name:
        return "cas_orthogonal"
    return "layers"


def dof_metrics(doc):
    m = {}
    # with --cas the experiments are listed; without, the layer experiment is the document itself
    for e in doc.get("experiments", [dict(doc, experiment="layers")]):
        key = dof_key(e.get("experiment", ""))
        for field in ("unknowns", "equations", "rank", "dof", "expected", "gap", "note", "method", "seconds"):
            m[f"{key}_{field}"] = e.get(field)
    skipped = doc.get("skipped")
    m["skipped"] = "; ".join(map(str, skipped)) if isinstance(skipped, list) else skipped
    m["peak_memory_mib"] = doc.get("peak_memory_mib")
    return m


def pick(doc, pointer):
    """RFC 6901 JSON pointer into doc; None when it is not there."""
    if doc is None:
        return None
    for token in pointer.lstrip("/").split("/") if pointer not in ("", "/") else []:
        token = token.replace("~1", "/").replace("~0", "~")
        if isinstance(doc, list):
            try:
                doc = doc[int(token)]
            except (ValueError, IndexError):
                return None
        elif isinstance(doc, dict) and token in doc:
            doc = doc[token]
        else:
            return None
    return doc if not isinstance(doc, (dict, list)) else json.dumps(doc)


def main():
    case_path, result_path, threads = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(case_path) as f:
        case = json.load(f)
    folder = os.path.dirname(os.path.abspath(case_path))
    dupin = case["dupin"]
    result = {"case": case["id"], "parameters": case["parameters"], "exit_code": 0, "message": "", "metrics": {}}
    t0 = time.monotonic()
    files = {}
    if case["command"] == "shell":
        design = os.path.join(folder, "design.json")
        write_json_atomically(design, case["spec"])
        out = os.path.join(folder, "out")
        p, _ = run([dupin, "--threads", threads, "shell", design, "-o", out, *case["args"]], folder, "shell")
        result["exit_code"], result["message"] = p.returncode, error_message(p.stderr) if p.returncode else ""
        if p.returncode == 0:
            result["metrics"] = shell_metrics(out)
        files = {"volume.json": os.path.join(out, "volume.json"), "cas.json": os.path.join(out, "cas.json")}
    else:  # dof
        mesh = case["spec"]["mesh"]
        mesh_file = mesh.get("file")
        p = None
        if "generate" in mesh:
            recipe = dict(mesh["generate"])
            kind = recipe.pop("kind")
            mesh_file = os.path.join(folder, "mesh.obj")
            p, _ = run([dupin, "generate", kind, *option_args(recipe), "-o", mesh_file], folder, "generate")
        if p is not None and p.returncode != 0:
            result["exit_code"], result["message"] = p.returncode, "generate: " + error_message(p.stderr)
        else:
            p, _ = run([dupin, "--threads", threads, "dof", mesh_file, *option_args(case["spec"].get("options", {})),
                        "--json", *case["args"]], folder, "dof")
            result["exit_code"], result["message"] = p.returncode, error_message(p.stderr) if p.returncode else ""
            if p.returncode == 0:
                with open(os.path.join(folder, "dof.json"), "w") as f:
                    f.write(p.stdout)
                doc = json.loads(p.stdout)
                result["metrics"] = dof_metrics(doc)
        files = {"dof.json": os.path.join(folder, "dof.json")}
    result["seconds"] = time.monotonic() - t0
    result["command"] = " && ".join(COMMANDS)
    if result["exit_code"] == 0:
        for column, where in case.get("collect", {}).items():
            name, _, pointer = where.partition("#")
            result["metrics"][column] = pick(load(files.get(name, os.path.join(folder, name))), pointer)
    write_json_atomically(result_path, result, sort_keys=False)


if __name__ == "__main__":
    main()
