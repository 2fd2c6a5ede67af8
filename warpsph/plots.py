"""Charts for the validation studies (PNG). matplotlib is an optional extra: ``pip install warpsph[plot]``."""

import os


def pyplot():
    """matplotlib.pyplot with a non-interactive backend, or a clear error naming the extra."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise RuntimeError("charts need matplotlib: pip install 'warpsph[plot]'") from None
    return plt


def save(fig, path: str):
    """Write the figure to ``path`` via a temporary file and a rename."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    os.replace(tmp, path)
    fig.clf()
    pyplot().close(fig)
    return path
