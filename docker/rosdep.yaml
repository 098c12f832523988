# rosdep rules for the edt dependencies that the upstream index (ros/rosdistro rosdep/*.yaml)
# does not resolve on Ubuntu 24.04 noble. The Dockerfile registers this file as a rosdep source
# (/etc/ros/rosdep/sources.list.d/50-edt.list). Key names follow the upstream "<name>-pip"
# convention; keep them in sync with tests/static/rosdep_index.yaml.
python3-numba-pip:          # upstream python3-numba has rules for bionic and focal only
  debian:
    pip:
      packages: [numba]
  ubuntu:
    pip:
      packages: [numba]
python3-ppigrf-pip:         # no ppigrf key upstream (IGRF-14 coefficients of the igrf field model)
  debian:
    pip:
      packages: [ppigrf]
  ubuntu:
    pip:
      packages: [ppigrf]
python3-rosbags-pip:        # no rosbags key upstream
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-distributed-pip:    # dask[distributed] at the requirements.txt version (edt campaign)
  debian:
    pip:
      packages: ["dask[distributed]"]
  ubuntu:
    pip:
      packages: ["dask[distributed]"]
python3-pyarrow-pip:        # pyarrow at the requirements.txt version (campaign Parquet results)
  debian:
    pip:
      packages: [pyarrow]
  ubuntu:
    pip:
      packages: [pyarrow]
python3-pyiri-pip:          # no PyIRI key upstream (IRI electron densities of the ionosphere: iri)
  debian:
    pip:
      packages: [pyiri]
  ubuntu:
    pip:
      packages: [pyiri]
python3-pymsis-pip:         # no pymsis key upstream (NRLMSIS densities of the atmosphere: nrlmsis)
  debian:
    pip:
      packages: [pymsis]
  ubuntu:
    pip:
      packages: [pymsis]
