"""The report machinery the stages share: figures (PNG), colours, markdown text, anchors, the run's answer."""

__all__: list[str] = []
