from glob import glob

from setuptools import find_packages, setup

package_name = 'tensegrity_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/data', glob('data/*')),
    ],
    package_data={package_name: ['data/*', 'design/specs/*.yaml']},
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tensegrity toolkit maintainers',
    maintainer_email='maintainers@tensegrity.invalid',
    description=(
        'Multi-axis dead-band controller, co-ordinate transformations and '
        'describing-function stability analysis (thesis ch. 4).'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller = tensegrity_control.nodes:controller_main',
            'tensegrity-stability = tensegrity_control.cli.stability_cli:main',
            'tensegrity-demand = tensegrity_control.cli.demand_cli:main',
            'tensegrity-design = tensegrity_control.cli.design_cli:main',
            'tensegrity-plan = tensegrity_control.cli.plan_cli:main',
            'demand_generator = tensegrity_control.nodes:demand_generator_main',
            'view = tensegrity_control.nodes:view_main',
            'tensegrity-stability-plots = tensegrity_control.cli.stability_plots_cli:main',
            'tensegrity-plot = tensegrity_control.cli.plot_cli:main',
            'tensegrity-twin = tensegrity_control.cli.twin_cli:main',
            'tensegrity-scenario = tensegrity_control.cli.scenario_cli:main',
            'tensegrity-kinematics = tensegrity_control.cli.kinematics_cli:main',
        ],
    },
)
