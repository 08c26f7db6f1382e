"""The linkage model files (``linkage.sdf``, and the ``package.xml`` that names them
``package://yaw_drake``). This directory stays at the top of the repository; pyproject.toml
ships it as the subpackage ``yaw_drake.sdf``, so ``importlib.resources`` finds it in a plain
and in an editable install alike (``yaw_drake.model.linkage.SDF_DIR``)."""
