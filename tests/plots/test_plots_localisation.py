"""The localisation figures draw what they are given (rdkbook.plots.localisation)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rdkbook.planning.localisation_error import LocalisationErrorMap  # noqa: E402
from rdkbook.planning.maps import map_from_boxes  # noqa: E402
from rdkbook.plots import plot_localisation_error, plot_particles, plot_scan  # noqa: E402
from rdkbook.robot.laser import scan  # noqa: E402


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


M = map_from_boxes(2.0, 1.0, 0.05, ("carpet",), [(1.0, 1.2, 0.0, 0.5)])


def test_sigma_is_drawn_in_centimetres_with_obstacles_grey(ax):
    sigma = np.where(M.obstacle, np.nan, np.linspace(0.01, 0.05, M.shape[1])[None, :].repeat(M.shape[0], 0))
    e = LocalisationErrorMap(sigma, sigma[None], M.resolution, 5.0, 0.39)
    base, image, bar = plot_localisation_error(ax, e, M)
    np.testing.assert_allclose(image.get_array(), sigma * 100)
    assert image.get_clim() == (0, pytest.approx(5.0))
    grey = np.ma.filled(base.get_array(), np.nan)
    assert np.isnan(grey[0, 0]).all() and (grey[2, 21] == 0.6).all()
    assert bar.ax is not ax


def test_scan_rays_end_at_the_returns(ax):
    pose = (0.5, 0.25, 0.0)
    readings = scan(M.obstacle, M.resolution, pose)
    hits, misses, points = plot_scan(ax, pose, readings, every=1)
    ahead = points.get_offsets()[np.argmin(np.abs(points.get_offsets()[:, 1] - 0.25))]
    assert ahead[0] == pytest.approx(1.0, abs=0.01)         # the block's face straight ahead
    assert len(hits.get_segments()) == int((readings < 4.0).sum())
    assert len(misses.get_segments()) == int((readings >= 4.0).sum())


def test_particles_heavier_darker(ax):
    (cloud,) = plot_particles(ax, np.array([[0.1, 0.2, 0.0], [0.3, 0.4, 0.0]]), [0.2, 0.8])
    np.testing.assert_allclose(cloud.get_offsets(), [[0.1, 0.2], [0.3, 0.4]])
    alpha = cloud.get_facecolors()[:, 3]
    assert alpha[1] == pytest.approx(1.0) and alpha[0] < 0.5
