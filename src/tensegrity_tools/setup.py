from glob import glob

from setuptools import find_packages, setup

package_name = 'tensegrity_tools'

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
    description='Command-line tools without ros2cli: topic echo/pub, demands, bags.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'tensegrity-topic = tensegrity_tools.topic_cli:main',
            'tensegrity-bag = tensegrity_tools.bag_cli:main',
        ],
    },
)
