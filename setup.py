"""Builds the C++ hydrodynamics/dynamics extension (core.sim._native) with pybind11."""
from glob import glob

from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

ext = Pybind11Extension(
    "core.sim._native",
    sources=["core/sim/native/bindings.cpp", "core/sim/native/design_bindings.cpp"],
    include_dirs=["core/sim/native"],
    depends=sorted(glob("core/sim/native/*.hpp")),  # a header edit rebuilds the extension
    cxx_std=17,
    extra_compile_args=["-O3"],
    libraries=["dl"],  # NLopt is loaded at run time (nlopt_c.hpp)
)

setup(ext_modules=[ext], cmdclass={"build_ext": build_ext})
