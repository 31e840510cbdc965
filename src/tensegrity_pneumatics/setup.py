from glob import glob

from setuptools import find_packages, setup

package_name = 'tensegrity_pneumatics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/data', glob('data/*')),
    ],
    package_data={package_name: ['data/*']},
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tensegrity toolkit maintainers',
    maintainer_email='maintainers@tensegrity.invalid',
    description=(
        'Pneumatic artificial muscle, valve and supply-line models, force lookup table '
        'and node (thesis ch. 6).'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'force_lookup = tensegrity_pneumatics.nodes:force_lookup_main',
            'plant = tensegrity_pneumatics.nodes:plant_main',
            'twin = tensegrity_pneumatics.nodes:leak_detector_main',  # the executable's name stays
            'kinematics = tensegrity_pneumatics.nodes:kinematics_main',
            'shape = tensegrity_pneumatics.nodes:shape_main',
            'tensegrity-workspace = tensegrity_pneumatics.workspace_cli:main',
        ],
    },
)
