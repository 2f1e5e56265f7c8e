"""judder.maneuvers"""
