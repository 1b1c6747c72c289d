# The software of every rule (used with --software-deployment-method conda). The rules run
# `python -m mpac...` from the repository root, so the package itself comes from the checkout.
# Keep these in step with pyproject.toml.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - "torch>=2.4,<2.15"
      - "numpy>=1.26"
      - "gymnasium>=1.0,<1.6"
      - "ale-py>=0.11,<0.13"
      - "hydra-core>=1.3,<1.4"
      - "omegaconf>=2.3"
      - "pandas>=2.0"
      - "matplotlib>=3.8"
      - "tqdm>=4.60"
      - "pyyaml>=6.0"
      - "scipy>=1.10"
      - "rliable>=1.2"
      - "jsonschema>=4.0"
      - "opencv-python-headless>=4.8"
