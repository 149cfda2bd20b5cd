from setuptools import find_packages, setup

setup(
    name="papl",
    version="0.1.0",
    description="Phase-Aware Policy Learning (PAPL): a Go1 quadruped riding a skateboard, in PyBullet",
    packages=find_packages(include=["papl", "papl.*"]),
    package_data={"papl": ["configs/*.yaml"]},
    python_requires=">=3.10",
    install_requires=[
        "torch==2.13.0",
        "rsl-rl-lib==5.5.1",
        "pybullet==3.2.7",
        "numpy",
        "opencv-python-headless",
        "pyyaml",
        "tensorboard",
        "matplotlib",
        "tqdm",
        "scikit-learn",
    ],
    extras_require={"dev": ["pytest"]},
)
