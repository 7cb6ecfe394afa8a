"""The browser recorder: `python -m carrt.record --web` (carrt/record.py dispatches here).

    games      the seam to a game: its keys, frames, step, progress and dataset (minigrid's)
    journal    every step on disk as it is taken (JSON Lines, fsynced): --resume, --finish
    recording  one recording's state and messages, checked whole before anything changes
    server     the Starlette app (the token gate, the routes) and uvicorn serving it
    page       the page: HTML, style and script in one string
    cli        --web / --resume / --finish: compose, journal, serve, save

Importing this package imports none of them: the keyboard recorder never pays for the server.
"""
