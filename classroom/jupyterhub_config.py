"""JupyterHub configuration of the classroom (``make hub``; classroom/hub.py sets the class up).

The hub runs as root; its local process spawner starts each user's JupyterLab as that Linux
user, from the course's shared venv, with the Jupyter configuration of the user's role: the
instructor gets formgrader, students the Assignment List. Every setting that depends on the
class (accounts, folders, port) comes from ``$ROTATIONS_HUB_STATE/classroom.json``.
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from classroom.hub import PROXY, STATE_ENV, Classroom

c = get_config()  # noqa: F821  (injected by traitlets' config loader)

room = Classroom.load(os.environ[STATE_ENV])

# --- who may log in ---------------------------------------------------------------------------
# NOT FOR PRODUCTION: the demo authenticator has one password for the instructor and one shared
# by the students (in classroom.json, printed by make hub): a student who knows it can log in
# as any other student. On a real hub change this one line to
#   c.JupyterHub.authenticator_class = "pam"   # the users' own Linux passwords
# or to an OAuthenticator (pip install oauthenticator), e.g. "github" or "generic-oauth" with
# its client id and secret; keep the allowed and admin users below.
c.JupyterHub.authenticator_class = "shared-password"
c.SharedPasswordAuthenticator.user_password = room.password
c.SharedPasswordAuthenticator.admin_password = room.admin_password
c.Authenticator.allowed_users = set(room.users)
c.Authenticator.admin_users = {room.instructor}

# --- where the hub listens and keeps its state (outside the repository) ---------------------
c.JupyterHub.bind_url = room.url
c.JupyterHub.hub_bind_url = f"http://127.0.0.1:{room.port + 1}"
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{room.port + 2}"
c.ConfigurableHTTPProxy.command = [str(PROXY)]
c.ConfigurableHTTPProxy.pid_file = str(room.state / "proxy.pid")
c.JupyterHub.db_url = f"sqlite:///{room.state / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(room.state / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(room.state / "jupyterhub.pid")
c.JupyterHub.cleanup_servers = True

# --- each user's server: that Linux user, the shared venv, the role's configuration ----------
c.JupyterHub.spawner_class = "localprocess"
c.Spawner.cmd = [str(room.venv / "bin" / "jupyterhub-singleuser")]
c.Spawner.default_url = "/lab"
c.Spawner.notebook_dir = "~"
# JupyterLab with nbgrader's extensions takes a while to start on a busy machine.
c.Spawner.http_timeout = 180
c.Spawner.start_timeout = 240
c.Spawner.args = [
    "--ServerApp.shutdown_no_activity_timeout=3600",
    "--LabApp.news_url=None",
    "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
]


def _role_environment(spawner):
    """The role's configuration path, the exchange, and for the instructor the seed."""
    spawner.environment.update(room.environment(spawner.user.name))


c.Spawner.pre_spawn_hook = _role_environment
