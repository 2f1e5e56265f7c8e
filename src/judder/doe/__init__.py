"""judder.doe"""
