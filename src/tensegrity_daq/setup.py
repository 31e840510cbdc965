from glob import glob

from setuptools import find_packages, setup

package_name = 'tensegrity_daq'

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
    extras_require={'nidaqmx': ['nidaqmx']},
    zip_safe=True,
    maintainer='Tensegrity toolkit maintainers',
    maintainer_email='maintainers@tensegrity.invalid',
    description=(
        'DAQ node for the real rig (NI-DAQmx backend), calibration and fail-safe valves '
        '(thesis ch. 5).'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'daq = tensegrity_daq.nodes:daq_main',
            'tensegrity-daq-calibrate = tensegrity_daq.calibrate_cli:main',
            'tensegrity-daq-setup = tensegrity_daq.setup_cli:main',
        ],
    },
)
