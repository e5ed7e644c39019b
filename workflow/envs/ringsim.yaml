# The software of every rule, for `snakemake --sdm conda` (the default runs in the environment Snakemake itself
# runs in, where `pip install ".[workflow]"` put ringsim). ringsim itself is built from this repository by
# ringsim.post-deploy.sh once the environment exists.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python >=3.10,<3.14
  - pip
  - cxx-compiler            # the C++17 core
  - cmake >=3.21
  - ninja
  - eigen >=3.4
  - pybind11 >=2.13
  - scikit-build-core >=0.10
  - numpy >=1.24
  - scipy >=1.10
  - xarray >=2023.1
  - netcdf4 >=1.6
  - pyyaml >=6
  - jsonschema >=4.18
  - pandas >=2.0
  - matplotlib-base >=3.7
  - jinja2 >=3.1            # the report's and tables' HTML templates (reports/templates/)
