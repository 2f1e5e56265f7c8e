"""judder.vehicle"""
