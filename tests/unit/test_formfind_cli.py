import json

from tensegrity_formfind import formfind_cli, sizing_cli
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def test_cli_actuates_and_writes(repo, tmp_path, capsys):
    out, png = tmp_path / 'r.yaml', tmp_path / 'r.png'
    code = formfind_cli.main(
        [
            str(STRUCTURES_DIR / 'thesis_example.yaml'),
            '--actuate',
            'A1C2=-1',
            '--json',
            '--out',
            str(out),
            '--plot',
            str(png),
            '--no-progress',
        ]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data['converged'] and data['stable'] and data['mechanisms'] == 0
    assert out.stat().st_size > 1000 and png.stat().st_size > 20000


def test_cli_bad_argument(repo, capsys):
    assert formfind_cli.main([str(STRUCTURES_DIR / 'rig.yaml'), '--actuate', 'XX=5']) == 2
    assert "unknown member 'XX'" in capsys.readouterr().err


def test_size_cli(capsys):
    assert sizing_cli.main(['strut', '--compression', '3562', '--length', '0.2278', '--json']) == 0
    d = json.loads(capsys.readouterr().out)
    assert round(d['diameter_mm'], 2) == 13.52
