"""judder.elements"""
