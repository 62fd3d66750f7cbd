from Cython.Build import cythonize
from setuptools import Extension, find_packages, setup

package_name = 'snake_model'


# The physics kernels, compiled ahead of time (Cython pure-Python mode: each .py also runs as
# plain Python, for debugging, when the source folder comes first on sys.path).
KERNELS = ['physics.dynamics', 'physics.statics_chain', 'physics.statics_kkt', 'physics.integrator']
ext_modules = cythonize(
    [Extension(f'{package_name}.{name}', [f"{package_name}/{name.replace('.', '/')}.py"],
               extra_compile_args=['-O3']) for name in KERNELS],
    compiler_directives={'language_level': 3},  # bounds checks are off per kernel function
    quiet=True,
)

setup(
    name=package_name,
    ext_modules=ext_modules,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Snake Robot Team',
    maintainer_email='snake-robot-team@example.com',
    description=(
        'The snake robot model without ROS: planar physics (compiled kernels), gait and '
        'grounding rules, energy, the study definitions and the offline engine.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
