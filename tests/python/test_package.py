"""The installed package as an editor and help() see it: the type stubs and the py.typed marker
are installed beside the extension, they declare the public functions with their argument names,
and every public name has a docstring."""
import inspect
import pathlib

import mixedloop as ml

PUBLIC = [n for n in dir(ml) if not n.startswith("_") and n not in {"annotations"}]


def test_stubs_and_marker_are_installed():
    package = pathlib.Path(ml.__file__).parent
    assert (package / "py.typed").is_file()
    stub = (package / "_core.pyi").read_text()
    for declaration in ["def analyze_kinematics(model: Model, task: Actuation, data: Data, q:",
                        "def load_config(path: str) -> RunConfig:", "class Data:", "def effort(self)"]:
        assert declaration in stub, declaration


def test_every_public_name_has_a_docstring():
    missing = [n for n in PUBLIC
               if (inspect.isclass(getattr(ml, n)) or callable(getattr(ml, n))) and not inspect.getdoc(getattr(ml, n))]
    assert not missing, f"no docstring: {missing}"
    assert "Closes every loop by Newton iteration" in ml.solve_loop_closure.__doc__
