"""The Jupyter server's side of a slider: the kernel's messages sent to the browser without delay.

A slider in JupyterLab sends its next value only once the kernel has said it is done with the last
(ipywidgets keeps one message in flight per widget), so a drag runs at one value per round trip.
The Jupyter server writes the kernel's messages to the browser's websocket with Nagle's algorithm on
(tornado's default): after a busy status, the slider's echo and the idle status wait for the browser to
acknowledge the first, which its TCP stack delays by up to 40 ms. Dragging notebook 08's slider on these
machines, the idle reached the page 46-55 ms after the kernel sent it, and a value took 59-71 ms; without
Nagle's wait, 25-28 and 47-50 ms (`benchmarks/README.md`, the eighth round).

`NoDelayKernelConnection` turns Nagle off (``TCP_NODELAY``) on each kernel websocket. `tpskin lab`
starts JupyterLab with it; elsewhere, name it in the server's configuration::

    jupyter lab --ServerApp.kernel_websocket_connection_class=tpskin.labserver.NoDelayKernelConnection

or enable this module as a server extension (``jupyter server extension enable tpskin.labserver``),
which installs it when the server uses the default connection class. Only the Jupyter server imports
this module.
"""

from __future__ import annotations

from jupyter_server.services.kernels.connection.channels import ZMQChannelsWebsocketConnection

from .labsettings import KERNEL_CONNECTION

__all__ = ["KERNEL_CONNECTION", "NoDelayKernelConnection"]


class NoDelayKernelConnection(ZMQChannelsWebsocketConnection):
    """Jupyter server's kernel websocket connection, with ``TCP_NODELAY`` on its socket.

    Messages and their order are unchanged; each is written to the network as soon as it is sent.
    """

    def connect(self):
        """Set ``TCP_NODELAY`` on the browser's websocket, then connect as the default class does."""
        self.websocket_handler.set_nodelay(True)
        return super().connect()


def _jupyter_server_extension_points():
    return [{"module": "tpskin.labserver"}]


def _load_jupyter_server_extension(serverapp):
    """As a server extension: use `NoDelayKernelConnection` unless another class was configured."""
    settings = serverapp.web_app.settings
    configured = settings.get("kernel_websocket_connection_class")
    if configured is None or configured is ZMQChannelsWebsocketConnection:
        settings["kernel_websocket_connection_class"] = NoDelayKernelConnection
    elif configured is not NoDelayKernelConnection:
        serverapp.log.warning(
            "tpskin.labserver: the server uses %s for kernel websockets; left as it is "
            "(messages to the browser may wait up to 40 ms each)",
            configured.__name__,
        )
