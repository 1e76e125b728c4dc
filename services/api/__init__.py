"""REST API (FastAPI): missions, designs, health; `create_app` in app.py."""
