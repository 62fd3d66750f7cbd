import importlib.util
from pathlib import Path

from Cython.Build import cythonize
from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

package_name = 'snake_model'
HERE = Path(__file__).resolve().parent


# The physics kernels, compiled ahead of time (Cython pure-Python mode: each .py also runs as
# plain Python, for debugging, when the source folder comes first on sys.path).
KERNELS = ['physics.dynamics', 'physics.statics_chain', 'physics.statics_kkt', 'physics.integrator',
           'physics.l1qp']
ext_modules = cythonize(
    [Extension(f'{package_name}.{name}', [f"{package_name}/{name.replace('.', '/')}.py"],
               extra_compile_args=['-O3']) for name in KERNELS],
    compiler_directives={'language_level': 3},  # bounds checks are off per kernel function
    quiet=True,
)

# Beside each compiled kernel, the record of the source it was built from (kernel_stamp.py):
# the test session refuses to run a kernel whose .py changed since its build.
_spec = importlib.util.spec_from_file_location(
    'kernel_stamp', HERE / package_name / 'physics' / 'kernel_stamp.py')
kernel_stamp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kernel_stamp)
SOURCES = {f'{package_name}.{name}': HERE / package_name / f"{name.replace('.', '/')}.py"
           for name in KERNELS}


class BuildExtWithRecord(build_ext):
    def build_extension(self, ext):
        super().build_extension(ext)
        kernel_stamp.write(self.get_ext_fullpath(ext.name), SOURCES[ext.name])

setup(
    name=package_name,
    ext_modules=ext_modules,
    cmdclass={'build_ext': BuildExtWithRecord},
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
