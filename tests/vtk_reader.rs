//! The VTK outputs load in a real VTK reader (Debian's python3-vtk9, which `.ci/run`
//! installs): every file of `run.pvd` — fields, particles, membrane — reads back with the
//! sizes and arrays the run wrote, not only exists.

use std::process::Command;

mod common;

const CHECK: &str = r#"
import sys, xml.etree.ElementTree as ET
import vtk
d = sys.argv[1]
sets = ET.parse(d + "/run.pvd").getroot().find("Collection").findall("DataSet")
parts = {}
for s in sets:
    parts.setdefault(s.get("part"), []).append((float(s.get("timestep")), s.get("file")))
assert sorted(parts) == ["0", "1", "2"], parts
for part, files in parts.items():
    for t, f in files:
        path = d + "/" + f
        r = vtk.vtkXMLImageDataReader() if f.endswith(".vti") else vtk.vtkXMLPolyDataReader()
        r.SetFileName(path)
        r.Update()
        assert r.GetErrorCode() == 0, path
        o = r.GetOutput()
        if f.endswith(".vti"):
            cd = o.GetCellData()
            names = [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())]
            print(f, o.GetNumberOfCells(), ",".join(names))
            assert o.GetNumberOfCells() == 64 * 32 * 32, (path, o.GetNumberOfCells())
            for n in names:
                a = cd.GetArray(n)
                lo, hi = a.GetRange(-1) if a.GetNumberOfComponents() > 1 else a.GetRange()
                assert a.GetNumberOfTuples() == 64 * 32 * 32 and lo == lo and hi == hi, (path, n)
            if "phi" in names:
                lo, hi = cd.GetArray("phi").GetRange()
                assert 0.0 <= lo and hi <= 1.0 and hi > 0.99, (path, lo, hi)
                v = cd.GetArray("velocity")
                assert v.GetNumberOfComponents() == 3 and v.GetRange(0)[1] > 0.1, path
        else:
            pd = o.GetPointData()
            print(f, o.GetNumberOfPoints(), pd.GetArray("radius").GetValue(0))
            assert o.GetNumberOfPoints() == 2, path
            assert abs(pd.GetArray("radius").GetValue(0) - 50e-9) < 1e-15, path
            assert pd.GetArray("velocity").GetNumberOfComponents() == 3, path
print("ok")
"#;

#[test]
fn run_outputs_load_in_vtk() {
    let python = std::env::var("FOULSIM_VTK_PYTHON").unwrap_or_else(|_| "/usr/bin/python3".into());
    let probe = Command::new(&python).args(["-c", "import vtk"]).output();
    assert!(
        probe.as_ref().is_ok_and(|o| o.status.success()),
        "{python} cannot import vtk: install Debian's python3-vtk9 (.ci/run does), or point FOULSIM_VTK_PYTHON at a Python with vtk"
    );
    let dir = common::fresh_dir("vtk");
    common::foulsim_ok(common::TWO_PARTICLE_RUN, &dir);
    let out = Command::new(&python)
        .args(["-c", CHECK, dir.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("ok"),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
