from glob import glob

from setuptools import find_packages, setup

package_name = 'tensegrity_formfind'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/data', glob('data/*')),
        ('share/' + package_name + '/structures', glob(package_name + '/structures/*.yaml')),
    ],
    package_data={package_name: ['data/*', 'structures/*.yaml']},
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tensegrity toolkit maintainers',
    maintainer_email='maintainers@tensegrity.invalid',
    description=(
        'Form-finding, stiffness and sizing of tensegrity structures with finite nodes '
        '(thesis ch. 3), and the form_find service.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'formfind_service = tensegrity_formfind.nodes:formfind_service_main',
            'tensegrity-formfind = tensegrity_formfind.formfind_cli:main',
            'tensegrity-size = tensegrity_formfind.sizing_cli:main',
        ],
    },
)
