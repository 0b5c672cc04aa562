"""meshcat without its defaults' risks: an offline scene recorder, and a server bound to localhost.

meshcat's own ``Visualizer()`` starts its zmq/websocket server in a new session: the web server
listens on every interface (0.0.0.0 and [::]) and the process outlives its parent unless that parent
exits normally. pmsing instead

* records scenes for offline pages in process (:class:`OfflineWindow`): no server, no socket;
* serves live views (:class:`LocalServer`) from a child process whose web and zmq servers bind
  127.0.0.1 only (or an address the user asks for), which stops when told to, on SIGTERM or SIGINT
  of the parent (the parent's handler stops it), and by itself as soon as its parent is gone.

Run as ``python -m pmsing.views.meshcat_server --parent PID [--host 127.0.0.1]`` by
:class:`LocalServer` only.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from typing import Optional

#: Address live views bind to unless the user asks for another.
DEFAULT_HOST = "127.0.0.1"
#: How often the server checks that its parent is alive (ms).
PARENT_POLL_MS = 500
#: Seconds to wait for the server to report its URLs.
START_TIMEOUT = 30.0


class OfflineWindow:
    """A meshcat "window" that keeps the scene tree in process (as meshcat's server does) and turns
    it into a standalone page; it opens no socket and starts no process."""

    web_url = "(offline page)"

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()

    def send(self, command) -> None:
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        node = find_node(self.tree, path)
        if kind == "set_transform":
            node.transform = packed
        elif kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                if path[-1] in parent:
                    del parent[path[-1]]
            else:
                self.tree = SceneTree()

    def get_scene(self, extra: str = "", title: str = "pmsing motion") -> str:
        """The page: meshcat's viewer script, then the scene as base64 msgpack commands, then ``extra``
        (HTML and scripts of pmsing's own: camera, legend, readout)."""
        from meshcat.servers.tree import walk
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        commands = []
        for node in walk(self.tree):
            for blob in ([node.object] if node.object is not None else []) + list(node.properties) + \
                    [b for b in (node.transform, node.animation) if b is not None]:
                commands.append(create_command(blob))
        with open(os.path.join(VIEWER_ROOT, "main.min.js"), encoding="utf-8") as stream:
            script = stream.read()
        import html

        return _PAGE.format(script=script, commands="\n".join(commands), extra=extra, title=html.escape(title))

    def close(self) -> None:
        pass


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{script}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
{extra}
</body>
</html>
"""


class LocalServer:
    """A meshcat server in a child process, bound to ``host`` (127.0.0.1 by default)."""

    def __init__(self, host: str = DEFAULT_HOST) -> None:
        command = [sys.executable, "-u", "-m", "pmsing.views.meshcat_server", "--parent", str(os.getpid()),
                   "--host", host]
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                        stdin=subprocess.DEVNULL)
        self.zmq_url: Optional[str] = None
        self.web_url: Optional[str] = None
        try:
            for line in self.process.stdout:  # type: ignore[union-attr]
                text = line.decode("utf-8", "replace").strip()
                if text.startswith("zmq_url="):
                    self.zmq_url = text.split("=", 1)[1]
                elif text.startswith("web_url="):
                    self.web_url = text.split("=", 1)[1]
                if self.zmq_url and self.web_url:
                    break
        except Exception:
            self.stop()
            raise
        if not (self.zmq_url and self.web_url):
            self.stop()
            raise RuntimeError("the meshcat server exited before reporting its address")

    def __repr__(self) -> str:
        return f"LocalServer(web_url={self.web_url!r}, pid={self.process.pid})"

    def stop(self) -> None:
        """Stop the server and wait for it (idempotent)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout is not None:
            self.process.stdout.close()


def _serve(parent: int, host: str) -> None:
    import signal

    import tornado.ioloop
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):
        """meshcat's bridge with its web server bound to ``host`` (meshcat's listens on all interfaces)."""

        def make_app(self):
            app = super().make_app()
            listen = app.listen
            app.listen = lambda port, **kwargs: listen(port, address=host, **kwargs)
            return app

    bridge = LocalBridge(host=host)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    loop = tornado.ioloop.IOLoop.current()

    def watch() -> None:
        if os.getppid() != parent:  # re-parented: the parent is gone
            loop.stop()

    tornado.ioloop.PeriodicCallback(watch, PARENT_POLL_MS).start()
    signal.signal(signal.SIGTERM, lambda *_: loop.add_callback_from_signal(loop.stop))
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--parent", type=int, required=True)
    parser.add_argument("--host", default=DEFAULT_HOST)
    arguments = parser.parse_args()
    _serve(arguments.parent, arguments.host)
