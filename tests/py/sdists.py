"""Source distributions of the test tools as PyPI serves them (pip download --no-binary :all:),
fetched once into BUILD/sdist/<name>-<version>/ and checked against their sha256: the test
data of python-can and cantools that tests run dexmon against."""
import glob
import hashlib
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", "build")


def fetch_sdist(name, version, sha256=None):
    """The path of NAME==VERSION's sdist tarball (downloaded if not there yet); its sha256 must be
    the one given, when one is."""
    dest = os.path.join(ROOT, BUILD, "sdist", f"{name}-{version}")
    stem = f"{name}-{version}".replace("-", "_").lower()

    def found():
        return [p for p in glob.glob(os.path.join(dest, "*.tar.gz"))
                if os.path.basename(p).replace("-", "_").lower() == f"{stem}.tar.gz"]

    if not found():
        os.makedirs(dest, exist_ok=True)
        subprocess.run([sys.executable, "-m", "pip", "download", "-q", "--disable-pip-version-check",
                        "--no-binary", ":all:", "--no-deps", "-d", dest, f"{name}=={version}"], check=True)
    assert found(), f"pip download {name}=={version}: no {stem}.tar.gz in {dest}"
    tgz = found()[0]
    digest = hashlib.sha256(open(tgz, "rb").read()).hexdigest()
    assert sha256 is None or digest == sha256, f"{tgz}: sha256 {digest}, want {sha256}"
    return tgz
