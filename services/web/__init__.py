"""Server-rendered HTML pages (Jinja2, no front-end build): mission list, mission, design."""
from services.web.pages import router

__all__ = ["router"]
